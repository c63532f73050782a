//! `GET|PATCH /api/params`: the set the control loop applied, as it
//! published it (DESIGN §8 "one owner per state": the loop owns the
//! parameters in force; `crate::control::AppliedParams`).

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::params::{Params, ParamsPatch};

use super::AppState;
use super::control::confirm;
use super::error::ApiError;
use crate::control::{ControlCommand, Outcome};

/// The parameters the loop has applied, as it published them.
pub async fn get_params(State(state): State<AppState>) -> Json<Params> {
    Json(state.board.applied_params().params)
}

/// A partial update: all of it or none. 400 for malformed JSON or an
/// unknown field, 422 for a broken rule (field and rule named). A valid
/// change reaches the loop at its next tick, the admittance state kept;
/// the answer comes once a record shows it applied, with the set the loop
/// published as applied. If the loop does not take it in time it is
/// withdrawn (503) and never applied later. A PATCH that changes nothing
/// is answered with the set in force and not sent. PATCHes are serialised, so
/// each builds on the set the loop applied last. The recorder hears of
/// the change from the telemetry pump, in the loop's order.
pub async fn patch_params(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<Json<Params>, ApiError> {
    let patch: ParamsPatch = ApiError::parse_json(&body)?;
    let _one_at_a_time = state.patch_lock.lock().await;
    let current = state.board.applied_params().params;
    let next = current.patched(&patch);
    next.validate()
        .map_err(|e| ApiError::invalid(e.field, e.rule))?;
    // A change to nothing is answered, not sent: the loop would apply it
    // and the trial file record it, so a script re-sending its set grew
    // trial.json with every PATCH.
    if next == current {
        return Ok(Json(current));
    }
    let mut cmd = state
        .inbox
        .send(|seq| ControlCommand::Params { seq, params: next })?;
    match confirm(&state, &mut cmd).await {
        Ok(_) => {}
        Err(Outcome::Withdrawn) => {
            return Err(ApiError::Unavailable {
                message: "the control loop did not take the change in time; it was withdrawn and nothing changed",
            });
        }
        Err(Outcome::ParamsRefused) => {
            return Err(ApiError::Conflict {
                message: "the control loop refused the parameter set".to_owned(),
                rule: "a parameter set must validate as a whole".to_owned(),
            });
        }
        Err(_) => {
            return Err(ApiError::Unavailable {
                message: "the control loop did not confirm the change in time",
            });
        }
    }
    // The pump publishes a set before the records that carry its number,
    // so the acknowledging record's set is on the board already.
    let published = state.board.applied_params();
    if published.seq < cmd.seq {
        return Err(ApiError::Unavailable {
            message: "the control loop applied the change, but its published set lags; GET /api/params shortly",
        });
    }
    Ok(Json(published.params))
}
