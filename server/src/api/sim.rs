//! `POST /api/sim/hand` and `POST /api/sim/scenario` (sim backend only):
//! the bodies read here, the rules and the simulator in the operator
//! layer.

use std::sync::Arc;

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use serde_json::Value;
use tandem_core::protocol::sim::{HandRequest, SimReply};
use tandem_core::sim::{ScenarioKind, ScenarioPatch};

use super::error::ApiError;
use crate::operator::{Operator, body};

/// Sets the operator's hand (it falls back to zero unless refreshed
/// within the hand timeout, 500 ms by default).
pub async fn hand(
    State(op): State<Arc<Operator>>,
    body: Bytes,
) -> Result<Json<SimReply>, ApiError> {
    op.sim_backend()?;
    let req: HandRequest = serde_json::from_slice(&body).map_err(|e| body::bad_json(&e))?;
    Ok(Json(op.hand(&req)?))
}

/// Reads `{"scenario": "translate"|"arc", …scenario-file keys}`.
fn parse_scenario(body: &[u8]) -> Result<(ScenarioKind, ScenarioPatch), ApiError> {
    let value: Value = serde_json::from_slice(body).map_err(|e| body::bad_json(&e))?;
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
        serde_json::from_value(Value::Object(keys)).map_err(|e| body::bad_json(&e))?;
    Ok((kind, patch))
}

/// Starts a scripted person now (the world restarts with the scenario;
/// the controller's state is untouched).
pub async fn scenario(
    State(op): State<Arc<Operator>>,
    body: Bytes,
) -> Result<Json<SimReply>, ApiError> {
    op.sim_backend()?;
    let (kind, patch) = parse_scenario(&body)?;
    Ok(Json(op.scenario(kind, &patch)?))
}
