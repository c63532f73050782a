//! `POST /api/control/start|stop|estop|reset`.

use std::sync::atomic::Ordering;

use axum::Json;
use axum::extract::State;
use serde::Serialize;
use tandem_core::control::{ControlMode, ControlRequest, transition};

use super::error::ApiError;
use super::{ACK_TIMEOUT, AppState};
use crate::control::ControlCommand;

/// The answer: the state once the loop has applied the request.
#[derive(Debug, Serialize)]
pub struct ControlReply {
    /// The control state after the request.
    pub control: ControlMode,
    /// Grid time (s) of the tick that showed it.
    pub t: f64,
}

async fn request(
    state: &AppState,
    request: ControlRequest,
) -> Result<Json<ControlReply>, ApiError> {
    let from = state.board.latest().map(|r| r.control).unwrap_or_default();
    transition(from, request).map_err(|e| ApiError::Conflict {
        message: format!(
            "cannot {} while {}",
            format!("{request:?}").to_lowercase(),
            from.as_str()
        ),
        rule: e.rule.to_owned(),
    })?;
    let seq = state
        .inbox
        .send(|seq| ControlCommand::Request { seq, request })?;
    let record = state
        .board
        .wait_for_ack(seq, ACK_TIMEOUT)
        .await
        .ok_or(ApiError::Unavailable {
            message: "the control loop did not confirm the request in time",
        })?;
    Ok(Json(ControlReply {
        control: record.control,
        t: record.t,
    }))
}

/// Idle → running.
pub async fn start(State(state): State<AppState>) -> Result<Json<ControlReply>, ApiError> {
    request(&state, ControlRequest::Start).await
}

/// Ramp to zero, idle.
pub async fn stop(State(state): State<AppState>) -> Result<Json<ControlReply>, ApiError> {
    request(&state, ControlRequest::Stop).await
}

/// Clear a latch and the controller state.
pub async fn reset(State(state): State<AppState>) -> Result<Json<ControlReply>, ApiError> {
    request(&state, ControlRequest::Reset).await
}

/// Zero velocity at the next tick, latched. It bypasses the inbox (a
/// counter the loop reads every tick), so a full inbox cannot delay it.
pub async fn estop(State(state): State<AppState>) -> Result<Json<ControlReply>, ApiError> {
    state.estop.fetch_add(1, Ordering::SeqCst);
    let wait = async {
        loop {
            if let Some(r) = state
                .board
                .latest()
                .filter(|r| r.control == ControlMode::Estopped)
            {
                return Some(r);
            }
            if state.board.loop_ended() {
                return None;
            }
            tokio::time::sleep(std::time::Duration::from_millis(1)).await;
        }
    };
    let record = tokio::time::timeout(ACK_TIMEOUT, wait)
        .await
        .ok()
        .flatten()
        .ok_or(ApiError::Unavailable {
            message: "the control loop did not confirm the e-stop in time",
        })?;
    Ok(Json(ControlReply {
        control: record.control,
        t: record.t,
    }))
}
