//! `GET|PATCH /api/params`.

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::params::{Params, ParamsPatch};

use super::error::ApiError;
use super::{ACK_TIMEOUT, AppState};
use crate::control::ControlCommand;

/// The parameters in force (or at the next tick).
pub async fn get_params(State(state): State<AppState>) -> Result<Json<Params>, ApiError> {
    state
        .params
        .lock()
        .map(|p| Json(*p))
        .map_err(|_| ApiError::Unavailable {
            message: "parameters unavailable",
        })
}

/// A partial update: all of it or none. 400 for malformed JSON or an
/// unknown field, 422 for a broken rule (field and rule named). A valid
/// change reaches the loop at its next tick, the admittance state kept;
/// the answer comes once a record shows it applied.
pub async fn patch_params(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<Json<Params>, ApiError> {
    let patch: ParamsPatch = serde_json::from_slice(&body).map_err(|e| ApiError::bad_json(&e))?;
    let (seq, next) = {
        let mut params = state.params.lock().map_err(|_| ApiError::Unavailable {
            message: "parameters unavailable",
        })?;
        let next = params.patched(&patch);
        next.validate()
            .map_err(|e| ApiError::invalid(e.field, e.rule))?;
        let seq = state
            .inbox
            .send(|seq| ControlCommand::Params { seq, params: next })?;
        *params = next;
        (seq, next)
    };
    state
        .board
        .wait_for_ack(seq, ACK_TIMEOUT)
        .await
        .ok_or(ApiError::Unavailable {
            message: "the control loop did not confirm the change in time",
        })?;
    if let Some(recorder) = &state.recorder {
        recorder.params_changed(next);
    }
    Ok(Json(next))
}
