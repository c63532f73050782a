//! The seam between the dashboard and the server: every control goes
//! through the REST API (so a script and the dashboard see the same state)
//! and telemetry comes from `/ws/telemetry`.
//!
//! [`Api`] and [`TelemetryFeed`] are the two traits the app talks to. The
//! real implementations are in `native_*` (named threads, ureq and
//! tungstenite) and `web_*` (the browser's fetch and WebSocket); [`fake`]
//! holds in-memory stand-ins for tests. Every answer comes back as a
//! [`Response`]: the request and its typed [`Reply`] (decoded by the
//! transport that made the request, `reply.rs`) or why it failed.

mod drive_link;
mod endpoint;
mod failure;
pub mod fake;
mod fake_feed;
#[cfg(not(target_arch = "wasm32"))]
mod native_drive;
#[cfg(not(target_arch = "wasm32"))]
mod native_hand;
#[cfg(not(target_arch = "wasm32"))]
mod native_http;
#[cfg(not(target_arch = "wasm32"))]
mod native_ws;
mod reply;
mod request;
mod retry;
#[cfg(target_arch = "wasm32")]
mod web_drive;
#[cfg(target_arch = "wasm32")]
mod web_hand;
#[cfg(target_arch = "wasm32")]
mod web_http;
#[cfg(target_arch = "wasm32")]
mod web_ws;

pub use crate::model::feed::FeedEvent;
pub use drive_link::{DriveHello, DriveLink, DriveSocket};
pub use endpoint::Endpoint;
pub use failure::ApiFailure;
#[cfg(not(target_arch = "wasm32"))]
pub use native_http::NativeApi;
#[cfg(not(target_arch = "wasm32"))]
pub use native_ws::NativeFeed;
pub use reply::{Reply, Response};
pub use request::{
    ControlAction, HandForce, Request, ScenarioKind, ScenarioPatch, ScenarioRequest,
};
pub use retry::Backoff;
#[cfg(target_arch = "wasm32")]
pub use web_http::WebApi;
#[cfg(target_arch = "wasm32")]
pub use web_ws::WebFeed;

/// The REST side. Sending never blocks the UI; replies arrive later.
pub trait Api {
    /// Queues `request`.
    fn send(&mut self, request: Request);
    /// Moves the answers that have arrived since the last call into `out`,
    /// their replies typed.
    fn poll(&mut self, out: &mut Vec<Response>);
    /// Renews the operator's hand on the simulated object (`None`: let
    /// go), called every frame with the app's clock `now_s`. The transport
    /// posts it at a fixed rate on its own timer
    /// ([`crate::model::hold`]); failures come back through
    /// [`poll`](Self::poll) as `Request::SimHand` replies.
    fn hold_hand(&mut self, force: Option<HandForce>, now_s: f64);
    /// Renews the manual drive's deadman with the target `[v_x, v_y, ω]`
    /// (`None`: let go), called every frame with the app's clock `now_s`.
    /// The transport sends it on `/ws/drive` at a fixed rate on its own
    /// timer ([`crate::model::hold`]), a release once when let go.
    fn hold_drive(&mut self, target: Option<[f64; 3]>, now_s: f64);
    /// What the transport knows of the drive connection.
    fn drive_link(&self) -> DriveLink;
}

/// The telemetry side, reconnecting on its own.
pub trait TelemetryFeed {
    /// Moves the events that have arrived since the last call into `out`.
    fn poll(&mut self, out: &mut Vec<FeedEvent>);

    /// Drops the open connection, if any, and reconnects with back-off; a
    /// later [`poll`](Self::poll) reports it [`FeedEvent::Closed`] with
    /// `reason`.
    ///
    /// For a server that is gone while its socket still looks open: a
    /// half-open TCP connection never closes, and a browser whose main
    /// thread is starved (software WebGL) delivers the close only after
    /// seconds of queued telemetry.
    fn reconnect(&mut self, reason: &str);
}
