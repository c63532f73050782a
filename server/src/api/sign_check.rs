//! `GET`, `POST` and `DELETE /api/sign-check`: the guided sign check
//! (docs/hardware.md, "The sign check"). A POST starts it in the shadow
//! trial that is running; the person follows the prompts `GET` shows; the
//! verdict is filed with the pre-flight's, and holds a live Start on the
//! robot until it passes. Starting and cancelling are the operator's.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::State;
use axum::{Extension, Json};
use tandem_core::control::Role;
use tandem_core::protocol::control::EmptyBody;
use tandem_core::protocol::sign_check::SignCheckReply;

use super::error::ApiError;
use crate::live::Live;
use crate::operator::{Operator, body};

/// Where the sign check stands.
pub async fn get(State(op): State<Arc<Operator>>) -> Json<SignCheckReply> {
    Json(op.sign_check())
}

/// Starts it (`{}` or no body).
pub async fn start(
    State(op): State<Arc<Operator>>,
    State(live): State<Arc<Live>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<SignCheckReply>, ApiError> {
    body::optional::<EmptyBody>(&body)?;
    Ok(Json(op.start_sign_check(role, &live)?))
}

/// Cancels the running one, judging nothing.
pub async fn cancel(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
) -> Result<Json<SignCheckReply>, ApiError> {
    Ok(Json(op.cancel_sign_check(role)?))
}
