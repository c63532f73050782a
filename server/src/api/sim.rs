//! `POST /api/sim/hand` and `POST /api/sim/scenario` (sim backend only).

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use serde::{Deserialize, Serialize};

use super::AppState;
use super::error::ApiError;
use crate::backend::sim::{HandInput, ScenarioSpec, SimCommand, SimHandle};

/// Largest hand force the operator may apply (N).
pub const HAND_FORCE_MAX_N: f64 = 500.0;
/// Largest hand moment (N·m).
pub const HAND_TORQUE_MAX_NM: f64 = 100.0;

/// The request body: the person's force and moment on the object's end,
/// in {B}. Missing keys are 0.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandRequest {
    /// N.
    #[serde(default)]
    pub fx: f64,
    /// N.
    #[serde(default)]
    pub fy: f64,
    /// N·m.
    #[serde(default)]
    pub tau: f64,
}

/// Accepted.
#[derive(Debug, Serialize)]
pub struct SimReply {
    /// Always true.
    pub accepted: bool,
    /// The person now: `operator`, `translate` or `arc`.
    pub person: &'static str,
}

fn sim(state: &AppState) -> Result<&SimHandle, ApiError> {
    state.sim.as_ref().ok_or_else(|| ApiError::Conflict {
        message: format!(
            "the {} backend has no simulated person",
            state.backend.as_str()
        ),
        rule: "only with --backend sim".to_owned(),
    })
}

fn send(handle: &SimHandle, command: SimCommand) -> Result<(), ApiError> {
    if handle.send(command) {
        Ok(())
    } else {
        Err(ApiError::Unavailable {
            message: "the simulator is busy: try again",
        })
    }
}

/// Sets the operator's hand (it falls back to zero unless refreshed
/// within the hand timeout, 200 ms by default).
pub async fn hand(State(state): State<AppState>, body: Bytes) -> Result<Json<SimReply>, ApiError> {
    let handle = sim(&state)?;
    let req: HandRequest = serde_json::from_slice(&body).map_err(|e| ApiError::bad_json(&e))?;
    for (field, v, max, rule) in [
        (
            "fx",
            req.fx,
            HAND_FORCE_MAX_N,
            "must be finite and within ±500 N",
        ),
        (
            "fy",
            req.fy,
            HAND_FORCE_MAX_N,
            "must be finite and within ±500 N",
        ),
        (
            "tau",
            req.tau,
            HAND_TORQUE_MAX_NM,
            "must be finite and within ±100 N·m",
        ),
    ] {
        if !(v.is_finite() && v.abs() <= max) {
            return Err(ApiError::invalid(field, rule));
        }
    }
    send(
        handle,
        SimCommand::Hand(HandInput {
            fx_n: req.fx,
            fy_n: req.fy,
            tau_nm: req.tau,
        }),
    )?;
    Ok(Json(SimReply {
        accepted: true,
        person: "operator",
    }))
}

/// Starts a scripted person now: `{"scenario": "translate"|"arc", …}` with
/// the scenario file's keys.
pub async fn scenario(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<Json<SimReply>, ApiError> {
    let handle = sim(&state)?;
    let spec: ScenarioSpec = serde_json::from_slice(&body).map_err(|e| ApiError::bad_json(&e))?;
    spec.validate()
        .map_err(|e| ApiError::invalid(e.field, e.rule))?;
    send(handle, SimCommand::Scenario(spec))?;
    Ok(Json(SimReply {
        accepted: true,
        person: match spec.scenario {
            crate::backend::sim::ScenarioKind::Translate => "translate",
            crate::backend::sim::ScenarioKind::Arc => "arc",
        },
    }))
}
