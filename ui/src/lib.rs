//! `tandem-ui`: Tandem's dashboard, one eframe app (wgpu renderer) built
//! natively as the operator console and to wasm32 for the browser page that
//! `tandem serve` serves at `/`.
//!
//! The layers, lowest first. Each top-level module names (`crate::…`) only
//! the ones below it, so no import runs in a circle; `tests/layers.rs`
//! reads the sources to hold them to it.
//! - [`model`]: the dashboard's state in pure pieces (the live stream, the
//!   editors, the recordings, the review, the plots' choices, the banner's
//!   rules) and the functions that change each piece, on tandem-core's
//!   types only: nothing of the transport, the composition or the drawing.
//! - [`api`]: the transport. The REST requests and their routes
//!   ([`api::Request`]), the replies typed where a request is made
//!   ([`api::Reply`]), the telemetry and drive connections, with real
//!   native and web implementations and in-memory fakes. Of the model it
//!   takes only plain types: the telemetry messages, the feed's events, the
//!   control actions and the hold timers. [`gamepad`] and [`probe`] (what a
//!   test reads of a frame) sit beside it, on the model too.
//! - [`state`]: the [`state::Dashboard`], the pieces put together: it
//!   applies what comes in (telemetry events, typed replies) to the piece
//!   it changes and queues the requests the panels ask for.
//! - [`panels`]: one file per panel, `*_ui(&mut egui::Ui, …)` functions
//!   that draw the state and push requests.
//! - [`App`] (eframe) on top: it owns the connections, drains telemetry
//!   and replies into the state, draws the panels and sends what they
//!   asked for, and hands each frame to its probe's sink (`probe_file`
//!   natively). `native` and `web` (with [`web_paint`] and [`pace`]) start
//!   it.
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
