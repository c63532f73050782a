//! `GET|PATCH /api/params`: the set the control loop applied, and a
//! partial update of it through the operator layer (all of it or none:
//! 400 for malformed JSON or an unknown field, 422 naming the field and
//! the rule, 503 when the loop did not take it in time and it was
//! withdrawn).

use std::sync::Arc;

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::params::{Params, ParamsPatch};

use super::error::ApiError;
use crate::operator::{Operator, body};

/// The parameters the loop has applied, as it published them.
pub async fn get_params(State(op): State<Arc<Operator>>) -> Json<Params> {
    Json(op.params())
}

/// A partial update, answered with the set the loop applied.
pub async fn patch_params(
    State(op): State<Arc<Operator>>,
    body: Bytes,
) -> Result<Json<Params>, ApiError> {
    let patch: ParamsPatch = body::parse(&body)?;
    Ok(Json(op.patch_params(&patch).await?))
}
