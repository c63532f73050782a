//! `tandem-ui`: Tandem's dashboard, one eframe app (wgpu renderer) built
//! natively as the operator console and to wasm32 for the browser page that
//! `tandem serve` serves at `/`.
//!
//! The layers, outermost first:
//! - [`App`] (eframe): [`App::logic`] drains telemetry and REST replies into
//!   the model, [`App::ui`] draws the panels and sends what they asked for.
//! - [`panels`]: one file per panel, `*_ui(&mut egui::Ui, …)` functions.
//! - [`model`]: ring-buffer history with min/max pyramids, decimation to
//!   pixel columns, telemetry types, the parameter editor's state.
//! - [`api`]: the [`api::Api`] and [`api::TelemetryFeed`] seams with real
//!   native and web implementations and in-memory fakes.
//!
//! Nothing here validates parameters on its own: the editor uses
//! tandem-core's `Params::patched` and `Params::validate`, the server's
//! rules.
//!
//! ```
//! use tandem_ui::api::fake::{FakeFeed, FakeServer, synthetic_ticks};
//! let server = FakeServer::new();
//! let feed = FakeFeed::connected();
//! feed.push_ticks(synthetic_ticks(0.0, 500), 0);
//! let mut app = tandem_ui::App::new(Box::new(server.api()), Box::new(feed), 60.0);
//! let ctx = egui::Context::default();
//! let mut out = ctx.run_ui(egui::RawInput::default(), |ui| {
//!     app.logic(ui.ctx());
//!     app.ui(ui);
//! });
//! out.textures_delta.clear(); // no renderer here to upload the fonts
//! assert_eq!(app.state.live.ticks_received, 500);
//! ```

pub mod api;
mod app;
pub mod gamepad;
pub mod model;
#[cfg(not(target_arch = "wasm32"))]
pub mod native;
pub mod pace;
pub mod panels;
pub mod probe;
#[cfg(not(target_arch = "wasm32"))]
pub mod probe_file;
pub mod state;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod web_paint;

pub use app::App;
