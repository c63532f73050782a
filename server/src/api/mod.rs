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
mod calibration_lag;
mod control;
mod download;
mod drive;
mod error;
mod experiments;
mod guard;
mod openapi;
mod params;
mod preflight;
mod recordings;
mod sign_check;
mod sim;
mod state;
mod state_handler;
mod trial;
mod web;
mod ws;

use axum::Router;
use axum::middleware;
use axum::response::IntoResponse;
use axum::routing::{MethodFilter, MethodRouter, on};
use tandem_core::protocol::routes::{self, Route};

pub use auth::authorized;
pub use calibration_bap::MAX_FITS;
pub use download::MAX_DOWNLOADS;
pub use error::ApiError;
pub use openapi::openapi_json;
pub use state::{AppState, Books, Experiments, Recordings, Sockets, Tokens};
pub use web::{PageFile, PageFiles};

/// Each route's handler, by the route's one declaration
/// (`tandem_core::protocol::routes`): the router is built from this
/// table, and the tests hold it to `routes::ALL` and to the OpenAPI
/// document.
macro_rules! handlers {
    ($($route:path => $handler:expr),* $(,)?) => {
        vec![$(($route, on(filter($route.method), $handler))),*]
    };
}

/// axum's filter for a route's method.
fn filter(method: routes::Method) -> MethodFilter {
    match method {
        routes::Method::Get => MethodFilter::GET,
        routes::Method::Post => MethodFilter::POST,
        routes::Method::Put => MethodFilter::PUT,
        routes::Method::Patch => MethodFilter::PATCH,
        routes::Method::Delete => MethodFilter::DELETE,
    }
}

/// Every route and its handler.
fn table() -> Vec<(Route, MethodRouter<AppState>)> {
    handlers![
        routes::HEALTH => health,
        routes::STATE => state_handler::get_state,
        routes::GET_PARAMS => params::get_params,
        routes::PATCH_PARAMS => params::patch_params,
        routes::START => control::start,
        routes::STOP => control::stop,
        routes::ESTOP => control::estop,
        routes::RESET => control::reset,
        routes::MANUAL => control::manual,
        routes::SHADOW => control::shadow,
        routes::ARM => control::arm_automation,
        routes::DISARM => control::disarm_automation,
        routes::GET_TRIAL => trial::get_trial,
        routes::PUT_TRIAL => trial::put_trial,
        routes::SIM_HAND => sim::hand,
        routes::SIM_SCENARIO => sim::scenario,
        routes::CALIBRATION_RECORD => calibration::record,
        routes::CALIBRATION_BAP => calibration_bap::fit,
        routes::CALIBRATION_LAG => calibration_lag::fit,
        routes::PREFLIGHT => preflight::run,
        routes::PREFLIGHT_OVERRIDE => preflight::override_check,
        routes::SIGN_CHECK => sign_check::get,
        routes::SIGN_CHECK_START => sign_check::start,
        routes::SIGN_CHECK_CANCEL => sign_check::cancel,
        routes::SUBMIT_EXPERIMENT => experiments::submit,
        routes::EXPERIMENT => experiments::report,
        routes::CANCEL_EXPERIMENT => experiments::cancel,
        routes::EXPERIMENT_RUN => experiments::run_csv,
        routes::RECORDINGS => recordings::list,
        routes::RECORDING => recordings::file,
        routes::OPENAPI => openapi::document,
        routes::TELEMETRY_WS => ws::telemetry,
        routes::DRIVE_WS => drive::drive,
    ]
}

/// Every route the router serves.
#[must_use]
pub fn served_routes() -> Vec<Route> {
    table().into_iter().map(|(route, _)| route).collect()
}

/// The whole HTTP surface: every route behind the token but health.
pub fn router(state: AppState) -> Router {
    let (mut public, mut protected) = (Router::new(), Router::new());
    for (route, handler) in table() {
        if route.is_public() {
            public = public.route(route.path, handler);
        } else {
            protected = protected.route(route.path, handler);
        }
    }
    let protected = protected.route_layer(middleware::from_fn_with_state(
        state.tokens.clone(),
        auth::require_token,
    ));
    public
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
