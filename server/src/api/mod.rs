//! The REST door: REST under `/api`, the telemetry WebSocket at
//! `/ws/telemetry`, manual drive at `/ws/drive`, bearer-token auth on all
//! but `/api/health`. A handler reads its request into the operator
//! layer's typed request, calls [`crate::operator::Operator`] (which
//! validates it whole before anything reaches the loop and answers once a
//! telemetry record shows the loop applied it), and maps its refusal to a
//! status code.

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
mod params;
mod recordings;
mod sim;
mod state;
mod state_handler;
mod trial;
mod web;
mod ws;

use axum::Router;
use axum::http::Method;
use axum::middleware;
use axum::response::IntoResponse;
use axum::routing::{get, post};

pub use auth::authorized;
pub use calibration_bap::MAX_FITS;
pub use download::MAX_DOWNLOADS;
pub use error::ApiError;
pub use openapi::openapi_json;
pub use state::{AppState, Books, Experiments, Recordings, Sockets, Tokens};
pub use web::{PageFile, PageFiles};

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
            state.tokens.clone(),
            auth::require_token,
        ));
    Router::new()
        .route("/api/health", get(health))
        .merge(protected)
        .fallback(web::static_file)
        .layer(middleware::from_fn_with_state(
            state.live.clone(),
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
