//! `ApiError`: every way a request can fail, mapped to a status code and a
//! JSON body that names the field and the rule, never internals.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use tandem_core::protocol::error::ErrorBody;

use crate::operator::OperatorError;

/// A refused request. Refusals change nothing and never move the robot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ApiError {
    /// 401: no token, or the wrong one.
    Unauthorized,
    /// 404: no such route.
    NotFound,
    /// 400: not JSON, an unknown field or a wrong type.
    BadRequest {
        /// The parser's words (they name the field).
        message: String,
        /// The unknown field, where the parser named one.
        field: Option<String>,
    },
    /// 422: well-formed, but a value breaks its rule.
    Invalid {
        /// The field.
        field: String,
        /// The rule.
        rule: String,
    },
    /// 409: the request does not fit the current state.
    Conflict {
        /// What was refused.
        message: String,
        /// The rule.
        rule: String,
    },
    /// 503: the control loop cannot take it now. Nothing was changed.
    Unavailable {
        /// Why.
        message: &'static str,
    },
    /// 403: refused for where it came from (a foreign `Origin`).
    Forbidden {
        /// Why.
        message: String,
    },
    /// 403: the token's role may not do this (the field is `token`).
    Denied {
        /// The rule (`tandem_core::control::AuthorityRefusal::rule`).
        rule: &'static str,
    },
    /// 415: a body that is not `application/json`.
    UnsupportedMediaType {
        /// The content type sent (or "none").
        sent: String,
    },
}

pub(super) use crate::operator::body::serde_rule;

impl ApiError {
    /// 400 from a serde_json error, naming an unknown field if there is one.
    #[must_use]
    pub fn bad_json(e: &serde_json::Error) -> Self {
        crate::operator::body::bad_json(e).into()
    }

    /// Reads a JSON body as `T`: 400 for malformed JSON, and for a value of
    /// the wrong type 400 naming the field (by its path, `k1` or
    /// `runs[2].params.k1`) and what it must be.
    ///
    /// # Errors
    /// The body is not a `T`.
    pub fn parse_json<T: serde::de::DeserializeOwned>(body: &[u8]) -> Result<T, Self> {
        Ok(crate::operator::body::parse(body)?)
    }

    /// 422 for `field` breaking `rule`.
    #[must_use]
    pub fn invalid(field: &str, rule: &str) -> Self {
        Self::Invalid {
            field: field.to_owned(),
            rule: rule.to_owned(),
        }
    }

    /// The status code.
    #[must_use]
    pub fn status(&self) -> StatusCode {
        match self {
            Self::Unauthorized => StatusCode::UNAUTHORIZED,
            Self::NotFound => StatusCode::NOT_FOUND,
            Self::BadRequest { .. } => StatusCode::BAD_REQUEST,
            Self::Invalid { .. } => StatusCode::UNPROCESSABLE_ENTITY,
            Self::Conflict { .. } => StatusCode::CONFLICT,
            Self::Unavailable { .. } => StatusCode::SERVICE_UNAVAILABLE,
            Self::Forbidden { .. } | Self::Denied { .. } => StatusCode::FORBIDDEN,
            Self::UnsupportedMediaType { .. } => StatusCode::UNSUPPORTED_MEDIA_TYPE,
        }
    }
}

/// The operator layer's refusals, as REST answers them: 400 for a body
/// it could not read, 422 for a broken rule, 409 for the state, 403 for
/// the token, 503 for a loop that did not take it.
impl From<OperatorError> for ApiError {
    fn from(e: OperatorError) -> Self {
        match e {
            OperatorError::Malformed { message, field } => Self::BadRequest { message, field },
            OperatorError::Invalid { field, rule } => Self::Invalid { field, rule },
            OperatorError::Conflict { message, rule } => Self::Conflict { message, rule },
            OperatorError::Denied { rule } => Self::Denied { rule },
            OperatorError::Unavailable { message } => Self::Unavailable { message },
        }
    }
}

impl From<tandem_core::control::AuthorityRefusal> for ApiError {
    fn from(e: tandem_core::control::AuthorityRefusal) -> Self {
        Self::Denied { rule: e.rule() }
    }
}

impl ApiError {
    /// The body (`tandem_core::protocol::error::ErrorBody`): the words,
    /// and the field and the rule where there is one.
    #[must_use]
    pub fn body(&self) -> ErrorBody {
        let body = |error: &str, field: Option<&str>, rule: Option<&str>| ErrorBody {
            error: error.to_owned(),
            field: field.map(str::to_owned),
            rule: rule.map(str::to_owned),
        };
        match self {
            Self::Unauthorized => body(
                "missing or invalid token: send `Authorization: Bearer <token>` or `?token=`",
                None,
                None,
            ),
            Self::NotFound => body("no such route (see GET /api/openapi.json)", None, None),
            Self::BadRequest { message, field } => body(message, field.as_deref(), None),
            Self::Invalid { field, rule } => body(
                &format!("invalid `{field}`: {rule}"),
                Some(field),
                Some(rule),
            ),
            Self::Conflict { message, rule } => body(message, None, Some(rule)),
            Self::Unavailable { message } => body(message, None, None),
            Self::Forbidden { message } => body(message, None, None),
            Self::Denied { rule } => body(
                &format!("refused for this token: {rule}"),
                Some("token"),
                Some(rule),
            ),
            Self::UnsupportedMediaType { sent } => body(
                &format!(
                    "a request body must be JSON: send `Content-Type: application/json` (got {sent})"
                ),
                Some("Content-Type"),
                Some("application/json"),
            ),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status(), Json(self.body())).into_response()
    }
}
