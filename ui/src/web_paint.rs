//! Painting the page cheaply where the browser rasterises in software.
//!
//! `tandem-dev bench ui` (docs/dashboard.md, "Speed in the browser") showed
//! where a frame goes under SwiftShader, the WebGL that headless Chromium
//! and machines without a usable GPU get: nearly all of it is the GPU
//! process rasterising, at roughly a microsecond or more per triangle and
//! tens of milliseconds per blended full-canvas layer on two busy cores.
//! So the page:
//!
//! - never blends the panels' background over the cleared canvas: the
//!   panel fill is made transparent (egui then skips those shapes) and the
//!   canvas is cleared to that very colour instead — the same picture, one
//!   full-canvas layer less, on every machine;
//! - on a software rasteriser (or with `?paint=lite`) switches egui's
//!   feathering off: the anti-aliasing fringe doubles the triangles of
//!   every line and rounded shape, and the plots are mostly lines. Edges
//!   are then one pixel hard, and the plots skip their background fill
//!   (seven plots are half the canvas); `?paint=full` keeps both.
//!
//! The mode is published in the probe as `paint` (`lite` or `full`).

#[cfg(target_arch = "wasm32")]
use wasm_bindgen::JsCast;

#[cfg(target_arch = "wasm32")]
use crate::App;

/// The dashboard app as the page runs it: [`App`] plus the painting above.
#[cfg(target_arch = "wasm32")]
#[derive(Debug)]
pub struct WebApp {
    app: App,
    /// The panel fill of the light and the dark theme, as the canvas's
    /// clear colour.
    fills: [egui::Color32; 2],
    lite: bool,
    pacer: SharedPacer,
}

/// The page's [`Pacer`](crate::pace::Pacer), shared by the frames and the
/// socket's wake-up, on the page's clock.
#[cfg(target_arch = "wasm32")]
#[derive(Debug, Clone)]
pub struct SharedPacer {
    origin: web_time::Instant,
    pacer: std::sync::Arc<std::sync::Mutex<crate::pace::Pacer>>,
}

#[cfg(target_arch = "wasm32")]
impl Default for SharedPacer {
    fn default() -> Self {
        Self {
            origin: web_time::Instant::now(),
            pacer: std::sync::Arc::default(),
        }
    }
}

#[cfg(target_arch = "wasm32")]
impl SharedPacer {
    fn with<R>(&self, f: impl FnOnce(&mut crate::pace::Pacer, f64) -> R) -> R {
        let now = self.origin.elapsed().as_secs_f64();
        // One thread: the lock is never contended, and never poisoned
        // (nothing panics while holding it).
        let mut p = self
            .pacer
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        f(&mut p, now)
    }

    /// A socket message arrived: how long its repaint should wait.
    #[must_use]
    pub fn woken(&self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(self.with(crate::pace::Pacer::woken))
    }
}

#[cfg(target_arch = "wasm32")]
impl WebApp {
    /// Wraps `app`, setting up `ctx`'s styles and tessellation.
    pub fn new(mut app: App, ctx: &egui::Context, lite: bool, pacer: SharedPacer) -> Self {
        app.state.paint_lite = lite;
        let mut fills = [egui::Color32::TRANSPARENT; 2];
        for (i, theme) in [egui::Theme::Light, egui::Theme::Dark]
            .into_iter()
            .enumerate()
        {
            ctx.style_mut_of(theme, |s| {
                fills[i] = s.visuals.panel_fill;
                s.visuals.panel_fill = egui::Color32::TRANSPARENT;
            });
        }
        if lite {
            ctx.tessellation_options_mut(|o| o.feathering = false);
        }
        Self {
            app,
            fills,
            lite,
            pacer,
        }
    }
}

#[cfg(target_arch = "wasm32")]
impl eframe::App for WebApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        let floor = self.pacer.with(|p, now| {
            p.frame_started(now);
            p.floor_s()
        });
        self.app.repaint_floor = std::time::Duration::from_secs_f64(floor);
        self.app.logic(ctx);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let paint = if self.lite { "lite" } else { "full" };
        self.app.state.probe.value("paint", paint);
        self.app.ui(ui);
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        self.fills[usize::from(visuals.dark_mode)].to_normalized_gamma_f32()
    }
}

/// Whether to paint lite: `?paint=lite|full` if given, else whether the
/// browser's WebGL is a software rasteriser.
#[cfg(target_arch = "wasm32")]
#[must_use]
pub fn lite_wanted(asked: Option<&str>) -> bool {
    choose_lite(asked, webgl_renderer)
}

/// Whether the browser's WebGL is a software rasteriser (SwiftShader,
/// llvmpipe): then the page paints with glow, which draws several times
/// faster there than wgpu's shader; on a GPU it keeps wgpu.
#[cfg(target_arch = "wasm32")]
#[must_use]
pub fn software_webgl() -> bool {
    webgl_renderer().is_some_and(|r| is_software(&r))
}

/// `?paint=` if it says `lite` or `full`, else whether `renderer()` (asked
/// only then) names a software rasteriser.
pub fn choose_lite(asked: Option<&str>, renderer: impl FnOnce() -> Option<String>) -> bool {
    match asked {
        Some("lite") => true,
        Some("full") => false,
        _ => renderer().is_some_and(|r| is_software(&r)),
    }
}

/// Names of the software rasterisers browsers fall back to.
#[must_use]
pub fn is_software(renderer: &str) -> bool {
    let r = renderer.to_ascii_lowercase();
    ["swiftshader", "llvmpipe", "softpipe", "software"]
        .iter()
        .any(|name| r.contains(name))
}

/// The WebGL renderer's unmasked name, from a throwaway canvas (asking on
/// the page's own canvas would create its context with the wrong options
/// before eframe does).
#[cfg(target_arch = "wasm32")]
fn webgl_renderer() -> Option<String> {
    /// `UNMASKED_RENDERER_WEBGL` of `WEBGL_debug_renderer_info`.
    const UNMASKED_RENDERER: u32 = 0x9246;
    let document = web_sys::window()?.document()?;
    let canvas: web_sys::HtmlCanvasElement =
        document.create_element("canvas").ok()?.dyn_into().ok()?;
    let gl: web_sys::WebGl2RenderingContext =
        canvas.get_context("webgl2").ok()??.dyn_into().ok()?;
    gl.get_extension("WEBGL_debug_renderer_info").ok()??;
    let name = gl.get_parameter(UNMASKED_RENDERER).ok()?.as_string();
    // Free the context now rather than at garbage collection.
    if let Ok(Some(lose)) = gl.get_extension("WEBGL_lose_context")
        && let Ok(lose) = lose.dyn_into::<web_sys::WebglLoseContext>()
    {
        lose.lose_context();
    }
    name
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn software_rasterisers_paint_lite_unless_the_url_says() {
        let swiftshader = || {
            Some(
                "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero) (0x0000C0DE)), \
                 SwiftShader driver)"
                    .to_owned(),
            )
        };
        let gpu = || Some("ANGLE (NVIDIA, NVIDIA GeForce RTX 3060 Direct3D11)".to_owned());
        assert!(choose_lite(None, swiftshader));
        assert!(choose_lite(None, || Some(
            "llvmpipe (LLVM 15.0.6, 256 bits)".into()
        )));
        assert!(!choose_lite(None, gpu));
        assert!(!choose_lite(None, || None), "unknown: full");
        assert!(!choose_lite(Some("full"), swiftshader));
        assert!(choose_lite(Some("lite"), gpu));
        assert!(!choose_lite(Some("other"), gpu), "anything else: detected");
    }
}
