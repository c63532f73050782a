//! `POST /api/sim/hand` and `POST /api/sim/scenario` (sim backend only).

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use serde_json::Value;
use tandem_core::protocol::sim::{HandRequest, Person, SimReply};
use tandem_core::sim::{HandInput, Scenario, ScenarioKind, ScenarioPatch};

use super::AppState;
use super::error::ApiError;
use crate::backend::sim::{SimCommand, SimHandle};

/// Largest hand force the operator may apply (N).
pub const HAND_FORCE_MAX_N: f64 = 500.0;
/// Largest hand moment (N·m).
pub const HAND_TORQUE_MAX_NM: f64 = 100.0;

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
/// within the hand timeout, 500 ms by default).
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
        person: Person::Operator,
    }))
}

/// Parses `{"scenario": "translate"|"arc", …scenario-file keys}`: the
/// kind's defaults, then the server's `[sim.world]` keys, then the body's.
fn parse_scenario(body: &[u8], world: &ScenarioPatch) -> Result<Scenario, ApiError> {
    let value: Value = serde_json::from_slice(body).map_err(|e| ApiError::bad_json(&e))?;
    let Value::Object(mut keys) = value else {
        return Err(ApiError::BadRequest {
            message: "malformed request body: expected a JSON object".to_owned(),
            field: None,
        });
    };
    let kind: ScenarioKind = keys
        .remove("scenario")
        .as_ref()
        .and_then(Value::as_str)
        .ok_or_else(|| ApiError::invalid("scenario", "is required: \"translate\" or \"arc\""))?
        .parse()
        .map_err(|e: tandem_core::sim::ScenarioError| ApiError::invalid(e.field, e.rule))?;
    let patch: ScenarioPatch =
        serde_json::from_value(Value::Object(keys)).map_err(|e| ApiError::bad_json(&e))?;
    let scenario = Scenario::new(kind).patched(world).patched(&patch);
    scenario
        .validate()
        .map_err(|e| ApiError::invalid(e.field, e.rule))?;
    Ok(scenario)
}

/// Starts a scripted person now. The simulated world restarts with the
/// scenario (robot at the origin, object attached, script at t = 0); the
/// controller's state is untouched (reset and start it for a clean run).
pub async fn scenario(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<Json<SimReply>, ApiError> {
    let handle = sim(&state)?;
    let scenario = parse_scenario(&body, &state.sim_world)?;
    send(handle, SimCommand::Scenario(scenario))?;
    // The next trials record the scenario their person follows.
    if let (Some(recorder), Ok(value)) = (&state.recorder, serde_json::to_value(scenario)) {
        recorder.scenario(value);
    }
    Ok(Json(SimReply {
        accepted: true,
        person: scenario.kind.into(),
    }))
}
