//! `POST /api/control/start|stop|estop|reset|manual`,
//! `POST /api/automation/arm|disarm` and `PUT /api/shadow` (DESIGN §8):
//! each reads its body
//! into the operator layer's request and answers with its verdict
//! ([`crate::operator`] holds the rules: the transition table, who may
//! reset which e-stop, the recorder's admission).
//!
//! E-stop is never refused: a body it cannot read still e-stops (source
//! `rest`).

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::State;
use axum::http::HeaderMap;
use axum::http::header::CONTENT_TYPE;
use axum::{Extension, Json};
use tandem_core::control::{EstopSource, Role};
use tandem_core::protocol::control::{
    AutomationReply, ControlReply, EmptyBody, EstopBody, ResetBody,
};
use tandem_core::protocol::shadow::ShadowReply;

use super::error::ApiError;
use super::guard::is_json;
use crate::operator::{Operator, body, estop_source};

/// Idle → running; a body with labels (`PUT /api/trial`'s object) labels
/// the trial this start opens, an empty body or `{}` keeps the labels in
/// force.
pub async fn start(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    let labels = body::start_labels(&body)?;
    Ok(Json(op.start(role, labels).await?))
}

/// Idle → manual; 403 for the automation token (a deadman is a person's).
pub async fn manual(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    body::optional::<EmptyBody>(&body)?;
    Ok(Json(op.manual(role).await?))
}

/// `PUT /api/shadow {"shadow": true|false}`: enter or leave shadow mode
/// (leaving: the operator's token only, 409 naming the rule the loop
/// refused it by).
pub async fn shadow(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ShadowReply>, ApiError> {
    let shadow = body::shadow(&body)?;
    Ok(Json(op.set_shadow(role, shadow).await?))
}

/// Ramp to zero, idle.
pub async fn stop(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    body::optional::<EmptyBody>(&body)?;
    Ok(Json(op.stop(role).await?))
}

/// Clear a latch and the controller state; `{"estop": N}` names the
/// e-stop press it clears (required while e-stopped).
pub async fn reset(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    let body: ResetBody = body::optional(&body)?;
    Ok(Json(op.reset(role, body.estop).await?))
}

/// Zero velocity at the next tick, latched, and never refused: a body
/// that is not JSON, or not an [`EstopBody`], presses as `rest`.
pub async fn estop(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    headers: HeaderMap,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    let claimed = if is_json(headers.get(CONTENT_TYPE)) {
        body::optional::<EstopBody>(&body)
            .ok()
            .and_then(|b| b.source)
    } else {
        Some(EstopSource::Rest)
    };
    Ok(Json(op.estop(estop_source(role, claimed)).await?))
}

/// `POST /api/automation/arm`: from a console (403 for the automation
/// token), lets the automation token start the controller on the robot
/// until the next e-stop press.
pub async fn arm_automation(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<AutomationReply>, ApiError> {
    body::optional::<EmptyBody>(&body)?;
    Ok(Json(op.arm_automation(role)?))
}

/// `POST /api/automation/disarm`: either token.
pub async fn disarm_automation(
    State(op): State<Arc<Operator>>,
    body: Bytes,
) -> Result<Json<AutomationReply>, ApiError> {
    body::optional::<EmptyBody>(&body)?;
    Ok(Json(op.disarm_automation()))
}
