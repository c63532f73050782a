//! `ApiError`: every way a request can fail, mapped to a status code and a
//! JSON body that names the field and the rule, never internals.

use axum::Json;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::control::InboxError;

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
    /// 415: a body that is not `application/json`.
    UnsupportedMediaType {
        /// The content type sent (or "none").
        sent: String,
    },
}

#[derive(Serialize)]
struct Body<'a> {
    error: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rule: Option<&'a str>,
}

impl ApiError {
    /// 400 from a serde_json error, naming an unknown field if there is one.
    #[must_use]
    pub fn bad_json(e: &serde_json::Error) -> Self {
        let message = format!("malformed request body: {e}");
        let field = message
            .split_once("unknown field `")
            .and_then(|(_, rest)| rest.split_once('`'))
            .map(|(name, _)| name.to_owned());
        Self::BadRequest { message, field }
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
            Self::Forbidden { .. } => StatusCode::FORBIDDEN,
            Self::UnsupportedMediaType { .. } => StatusCode::UNSUPPORTED_MEDIA_TYPE,
        }
    }
}

impl From<InboxError> for ApiError {
    fn from(e: InboxError) -> Self {
        Self::Unavailable {
            message: match e {
                InboxError::Full => "the control loop is busy: try again",
                InboxError::Closed => "the control loop has stopped",
            },
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.status();
        let invalid_msg;
        let body = match &self {
            Self::Unauthorized => Body {
                error: "missing or invalid token: send `Authorization: Bearer <token>` or `?token=`",
                field: None,
                rule: None,
            },
            Self::NotFound => Body {
                error: "no such route (see GET /api/openapi.json)",
                field: None,
                rule: None,
            },
            Self::BadRequest { message, field } => Body {
                error: message,
                field: field.as_deref(),
                rule: None,
            },
            Self::Invalid { field, rule } => {
                invalid_msg = format!("invalid `{field}`: {rule}");
                Body {
                    error: &invalid_msg,
                    field: Some(field),
                    rule: Some(rule),
                }
            }
            Self::Conflict { message, rule } => Body {
                error: message,
                field: None,
                rule: Some(rule),
            },
            Self::Unavailable { message } => Body {
                error: message,
                field: None,
                rule: None,
            },
            Self::Forbidden { message } => Body {
                error: message,
                field: None,
                rule: None,
            },
            Self::UnsupportedMediaType { sent } => {
                invalid_msg = format!(
                    "a request body must be JSON: send `Content-Type: application/json` (got {sent})"
                );
                Body {
                    error: &invalid_msg,
                    field: Some("Content-Type"),
                    rule: Some("application/json"),
                }
            }
        };
        (status, Json(body)).into_response()
    }
}
