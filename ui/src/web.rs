//! The browser entry: `static/index.html` calls [`start`] with its canvas.
//! The server is the page's own origin and the token comes from the page's
//! URL (`/?token=T`).

use std::cell::RefCell;

use wasm_bindgen::prelude::*;

use crate::App;
use crate::api::{Endpoint, WebApi, WebFeed};
use crate::probe::{FrameRate, frame_figures};
use crate::state::Dashboard;

/// Seconds of full-rate history kept in the browser.
const HISTORY_S: f64 = 90.0;

/// The canvas the probe is written on, the last JSON written, and the
/// frame rate.
struct ProbeSink {
    canvas: web_sys::HtmlCanvasElement,
    last: String,
    rate: FrameRate,
}

thread_local! {
    static CANVAS: RefCell<Option<ProbeSink>> = const { RefCell::new(None) };
}

/// Starts the dashboard in `canvas`.
///
/// # Errors
/// The page has no location, or eframe could not start (no WebGPU and no
/// WebGL2).
#[wasm_bindgen]
pub async fn start(canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    let location = web_sys::window().ok_or("no window")?.location();
    let origin = location.origin()?;
    let query = web_sys::UrlSearchParams::new_with_str(&location.search()?)?;
    let token = query.get("token").unwrap_or_default();
    // `?trial=NAME` opens that recorded trial for review.
    let trial = query.get("trial").filter(|t| !t.is_empty());
    let endpoint = Endpoint::new(&origin, &token);
    CANVAS.with(|c| {
        *c.borrow_mut() = Some(ProbeSink {
            canvas: canvas.clone(),
            last: String::new(),
            rate: FrameRate::default(),
        });
    });
    let options = web_options(query.get("renderer").as_deref());
    let lite = crate::web_paint::lite_wanted(query.get("paint").as_deref());
    eframe::WebRunner::new()
        .start(
            canvas,
            options,
            Box::new(move |cc| {
                let wake_api = cc.egui_ctx.clone();
                let wake_feed = cc.egui_ctx.clone();
                let pacer = crate::web_paint::SharedPacer::default();
                let feed_pacer = pacer.clone();
                let api = WebApi::new(endpoint.clone(), move || wake_api.request_repaint());
                // A socket message repaints no sooner than the pacing allows.
                let feed = WebFeed::new(&endpoint, move || {
                    wake_feed.request_repaint_after(feed_pacer.woken());
                });
                let mut app = App::new(Box::new(api), Box::new(feed), HISTORY_S);
                app.set_gamepad(Box::new(crate::gamepad::BrowserGamepads));
                app.on_frame(publish_probe);
                if let Some(name) = &trial {
                    app.open_trial(name);
                }
                Ok(Box::new(crate::web_paint::WebApp::new(
                    app,
                    &cc.egui_ctx,
                    lite,
                    pacer,
                )))
            }),
        )
        .await
}

/// How the page paints. Measured with `tandem-dev bench ui` (docs/dashboard.md,
/// "Speed in the browser"): under software WebGL (SwiftShader, what
/// headless Chromium and GPU-less machines get) a frame's time is almost
/// all fragment work in the GPU process, and egui-wgpu's fragment shader
/// carries a run-time branch into manual bilinear filtering with integer
/// modulo (for kittest's predictable snapshots) that a software rasteriser
/// pays on every pixel: a full-canvas fill cost several times what
/// egui_glow's plain shader costs. So on a software rasteriser the page
/// paints with glow (WebGL2); on a GPU it keeps wgpu like the native
/// console; `?renderer=wgpu|glow` chooses. Dithering (noise against
/// banding in gradients, which the dashboard does not draw) is off with
/// glow: it is per-pixel work too.
fn web_options(renderer: Option<&str>) -> eframe::WebOptions {
    // wgpu (WebGPU, else WebGL2) on a GPU, as natively; glow on a software
    // rasteriser, where wgpu's shader costs several times more per pixel
    // (docs/dashboard.md, "Speed in the browser"). `?renderer=` overrides.
    let glow = match renderer {
        Some("wgpu") => false,
        Some("glow") => true,
        _ => crate::web_paint::software_webgl(),
    };
    eframe::WebOptions {
        renderer: if glow {
            eframe::Renderer::Glow
        } else {
            eframe::Renderer::Wgpu
        },
        // Dithering hides banding on a GPU; in software it costs per pixel.
        dithering: !glow,
        ..eframe::WebOptions::default()
    }
}

/// Called once per drawn frame: adds the frame's figures to the probe —
/// egui's `frame` number (so a browser test sees that frames are drawn,
/// and how often), `fps` (over the last second), the newest drawn record's
/// tick time `drawn_t`, and what was lost on the way: `dropped` (messages,
/// counted by the server's `lagged` and here) and `records_missing` (gaps
/// in the records' grid index) — and writes it onto the canvas as
/// `data-probe` when it changed.
fn publish_probe(state: &mut Dashboard, frame: u64) {
    state.probe.value("frame", frame.to_string());
    CANVAS.with(|c| {
        let mut sink = c.borrow_mut();
        let Some(sink) = sink.as_mut() else {
            return;
        };
        frame_figures(&mut state.probe, &mut sink.rate, &state.live, state.now_s);
        let json = state.probe.to_json();
        if sink.last != json {
            // A failed attribute write only hides the probe from tests.
            let _ = sink.canvas.set_attribute("data-probe", &json);
            sink.last = json;
        }
    });
}
