//! The live API: REST under `/api`, the telemetry WebSocket at
//! `/ws/telemetry`, bearer-token auth on all but `/api/health`. Handlers
//! validate whole requests before anything reaches the control loop, send
//! it whole values through its inbox, and answer once a telemetry record
//! shows the loop applied them.

pub mod actions;
mod auth;
mod calibration;
mod calibration_bap;
mod control;
mod download;
mod drive;
mod error;
mod experiments;
mod guard;
mod openapi;
mod origin;
mod params;
mod recordings;
mod sim;
mod state_handler;
mod trial;
mod web;
mod ws;

use std::sync::Arc;
use std::sync::atomic::AtomicU64;
use std::time::Duration;

use axum::Router;
use axum::http::Method;
use axum::middleware;
use axum::response::IntoResponse;
use axum::routing::{get, post};
use tokio::sync::broadcast;

pub use auth::authorized;
pub use calibration_bap::MAX_FITS;
pub use download::MAX_DOWNLOADS;
pub use error::ApiError;
pub use openapi::openapi_json;
pub use origin::{normalize_allowed_origin, normalize_origin, origin_listed};
pub use web::{PageFile, PageFiles};

use crate::backend::BackendKind;
use crate::backend::go1::HardwareHandle;
use crate::backend::sim::SimHandle;
use crate::control::ControlInbox;
use crate::realtime::RealtimeReport;
use crate::telemetry::{StatusBoard, TelemetryBatch};

/// How long a handler waits for the loop to show its command applied.
pub const ACK_TIMEOUT: Duration = Duration::from_millis(500);

/// What every handler shares.
#[derive(Debug)]
pub struct Shared {
    /// The operator's token (the dashboard's URL, the native console).
    pub token: String,
    /// The automation token (scripts): it may not reset a person's e-stop,
    /// drive by hand, or start the robot unarmed.
    pub script_token: String,
    /// Automation's arming (`POST /api/automation/arm`), as the e-stop
    /// press it was armed after; see [`crate::control::automation`].
    pub automation: crate::control::automation::AutomationBoard,
    /// Which backend runs.
    pub backend: BackendKind,
    /// Held by a PATCH from reading the applied set until the loop's
    /// verdict: PATCHes apply one after another, each on top of the last,
    /// and reach the recorder in the order the loop applied them.
    pub patch_lock: tokio::sync::Mutex<()>,
    /// The control loop's inbox.
    pub inbox: ControlInbox,
    /// E-stop requests bypass the inbox: the loop reads this counter every tick.
    pub estop: Arc<AtomicU64>,
    /// The sim's inbox (sim backend only).
    pub sim: Option<SimHandle>,
    /// `[sim.world]` keys, laid under scenarios started live.
    pub sim_world: tandem_core::sim::ScenarioPatch,
    /// The hardware links (go1 backend only).
    pub hardware: Option<HardwareHandle>,
    /// Latest record and statistics.
    pub board: Arc<StatusBoard>,
    /// Subscribe here for telemetry (weak: the pump's drop ends the stream).
    pub telemetry: broadcast::WeakSender<Arc<TelemetryBatch>>,
    /// WebSocket clients' slots: bounded, stalled clients evicted.
    pub clients: Arc<crate::telemetry::ClientRegistry>,
    /// `[server] allowed_origins`, normalised: WebSocket upgrades from
    /// these origins are accepted besides the same origin.
    pub allowed_origins: Vec<String>,
    /// Messages lost by lagging clients, all together.
    pub lost_messages: AtomicU64,
    /// The loop period (s).
    pub period_s: f64,
    /// What real-time support the loop got.
    pub realtime: RealtimeReport,
    /// Open connections, their cap and counters (`crate::http`).
    pub connections: Arc<crate::http::Connections>,
    /// Experiment batches and their workers.
    pub experiments: Arc<crate::experiments::ExperimentStore>,
    /// The recorder (absent when recording is off).
    pub recorder: Option<crate::recorder::RecorderHandle>,
    /// Where recordings are written (absent when recording is off).
    pub recordings_dir: Option<std::path::PathBuf>,
    /// A start needs free space for this much trial (min).
    pub min_free_minutes: f64,
    /// Downloads (recordings, run logs) streaming now: at most
    /// `MAX_DOWNLOADS` permits.
    pub downloads: Arc<tokio::sync::Semaphore>,
    /// BAP fits running now: at most `calibration_bap::MAX_FITS` permits.
    pub fits: Arc<tokio::sync::Semaphore>,
    /// Manual drive's way into the loop: the one drive connection's
    /// ring and the counters.
    pub drive: Arc<crate::control::drive::DriveHandle>,
    /// Manual drive's limits (`[drive]`), which `/ws/drive` checks each
    /// message against before it reaches the loop.
    pub drive_limits: tandem_core::control::DriveLimits,
    /// The Foxglove port's books (its settings, clients, losses).
    pub foxglove: Arc<crate::foxglove::FoxgloveStats>,
    /// The labels of the next trials (`GET|PUT /api/trial`, a labelled
    /// start); the recorder reads the same store at each trial's start.
    pub labels: Arc<crate::trial_labels::LabelStore>,
    /// The workers every long-lived stream runs on, apart from the
    /// workers that answer requests (see [`crate::streaming`]).
    pub streaming: Arc<crate::streaming::StreamingRuntime>,
}

/// Handler state: cheap to clone.
pub type AppState = Arc<Shared>;

/// Every route: (method, path). The OpenAPI document is checked against it.
pub const ROUTES: &[(Method, &str)] = &[
    (Method::GET, "/api/health"),
    (Method::GET, "/api/state"),
    (Method::GET, "/api/params"),
    (Method::PATCH, "/api/params"),
    (Method::POST, "/api/control/start"),
    (Method::POST, "/api/control/stop"),
    (Method::POST, "/api/control/estop"),
    (Method::POST, "/api/control/reset"),
    (Method::POST, "/api/control/manual"),
    (Method::POST, "/api/automation/arm"),
    (Method::POST, "/api/automation/disarm"),
    (Method::GET, "/api/trial"),
    (Method::PUT, "/api/trial"),
    (Method::POST, "/api/sim/hand"),
    (Method::POST, "/api/sim/scenario"),
    (Method::POST, "/api/calibration/record"),
    (Method::POST, "/api/calibration/bap"),
    (Method::POST, "/api/experiments"),
    (Method::GET, "/api/experiments/{id}"),
    (Method::DELETE, "/api/experiments/{id}"),
    (Method::GET, "/api/experiments/{id}/runs/{file}"),
    (Method::GET, "/api/recordings"),
    (Method::GET, "/api/recordings/{file}"),
    (Method::GET, "/api/openapi.json"),
    (Method::GET, "/ws/telemetry"),
    (Method::GET, "/ws/drive"),
];

/// The whole HTTP surface.
pub fn router(state: AppState) -> Router {
    let protected = Router::new()
        .route("/api/state", get(state_handler::get_state))
        .route(
            "/api/params",
            get(params::get_params).patch(params::patch_params),
        )
        .route("/api/control/start", post(control::start))
        .route("/api/control/stop", post(control::stop))
        .route("/api/control/estop", post(control::estop))
        .route("/api/control/reset", post(control::reset))
        .route("/api/control/manual", post(control::manual))
        .route("/api/automation/arm", post(control::arm_automation))
        .route("/api/automation/disarm", post(control::disarm_automation))
        .route("/api/trial", get(trial::get_trial).put(trial::put_trial))
        .route("/api/sim/hand", post(sim::hand))
        .route("/api/sim/scenario", post(sim::scenario))
        .route("/api/calibration/record", post(calibration::record))
        .route("/api/calibration/bap", post(calibration_bap::fit))
        .route("/api/experiments", post(experiments::submit))
        .route(
            "/api/experiments/{id}",
            get(experiments::report).delete(experiments::cancel),
        )
        .route(
            "/api/experiments/{id}/runs/{file}",
            get(experiments::run_csv),
        )
        .route("/api/recordings", get(recordings::list))
        .route("/api/recordings/{file}", get(recordings::file))
        .route("/api/openapi.json", get(openapi::document))
        .route("/ws/telemetry", get(ws::telemetry))
        .route("/ws/drive", get(drive::drive))
        .route_layer(middleware::from_fn_with_state(
            state.clone(),
            auth::require_token,
        ));
    Router::new()
        .route("/api/health", get(health))
        .merge(protected)
        .fallback(web::static_file)
        .layer(middleware::from_fn_with_state(
            state.clone(),
            guard::browser_rules,
        ))
        .layer(middleware::from_fn(guard::json_errors))
        .with_state(state)
}

async fn health() -> impl IntoResponse {
    axum::Json(tandem_core::protocol::state::HealthReply {
        status: "ok".to_owned(),
        version: env!("CARGO_PKG_VERSION").to_owned(),
    })
}

#[cfg(test)]
mod tests;
