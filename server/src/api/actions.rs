//! The API's actions for the other front doors (the Foxglove port): the
//! very handlers of `PATCH /api/params` and `POST /api/control/*`, called
//! with the same bodies, so a request from there takes the same path (the
//! same validation, acknowledgement and trial event) and gets the same
//! answer (DESIGN §8: one owner per state, one way in). The Foxglove
//! port's control is the operator's: it is open only with
//! `--foxglove-control`, on loopback, to trusted origins.

use axum::Extension;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::control::{EstopPress, EstopSource, Role};
use tandem_core::params::Params;
use tandem_core::protocol::control::ControlReply;

use super::error::ApiError;
use super::{AppState, control, params};

/// `PATCH /api/params` with `body`.
///
/// # Errors
/// As the route answers: malformed or unknown (400), a broken rule (422),
/// refused (409) or not confirmed (503).
pub async fn patch_params(state: &AppState, body: Vec<u8>) -> Result<Params, ApiError> {
    params::patch_params(State(state.clone()), Bytes::from(body))
        .await
        .map(|j| j.0)
}

/// A control request of the transition table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// `POST /api/control/start`.
    Start,
    /// `POST /api/control/stop`.
    Stop,
    /// `POST /api/control/reset`.
    Reset,
}

/// `POST /api/control/{start|stop|reset}` with `body`.
///
/// # Errors
/// As the route answers (409 with the transition table's rule, …).
pub async fn control(
    state: &AppState,
    action: Action,
    body: Vec<u8>,
) -> Result<ControlReply, ApiError> {
    let (state, body) = (State(state.clone()), Bytes::from(body));
    let role = Extension(Role::Operator);
    let reply = match action {
        Action::Start => control::start(state, role, body).await,
        Action::Stop => control::stop(state, role, body).await,
        Action::Reset => control::reset(state, role, body).await,
    };
    reply.map(|j| j.0)
}

/// Presses the e-stop for `source` now, without waiting: never refused,
/// whatever else a client has pending.
#[must_use]
pub fn press_estop(state: &AppState, source: EstopSource) -> EstopPress {
    crate::control::estop_signal::press(&state.estop, source)
}

/// Waits for the loop to show `press` applied.
///
/// # Errors
/// The loop did not confirm in time (the press stays latched).
pub async fn confirm_estop(state: &AppState, press: EstopPress) -> Result<ControlReply, ApiError> {
    control::confirm_estop(state, press).await
}
