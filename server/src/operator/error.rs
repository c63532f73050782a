//! [`OperatorError`]: why the operator layer refused a request, in words
//! that name the field and the rule. Every door maps it to its own form
//! (REST: a status code and [`tandem_core::protocol::error::ErrorBody`];
//! Foxglove: a status line), so a refusal reads the same from each.

use thiserror::Error;

use crate::control::InboxError;

/// A refused request. A refusal changes nothing and never moves the robot.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum OperatorError {
    /// The request could not be read: not JSON, an unknown field or a
    /// wrong type.
    #[error("{message}")]
    Malformed {
        /// The parser's words (they name the field).
        message: String,
        /// The field, where the parser named one.
        field: Option<String>,
    },
    /// Well-formed, but a value breaks its rule.
    #[error("invalid `{field}`: {rule}")]
    Invalid {
        /// The field.
        field: String,
        /// The rule.
        rule: String,
    },
    /// The request does not fit the current state (the transition table,
    /// the recorder, the backend).
    #[error("{message} (rule: {rule})")]
    Conflict {
        /// What was refused.
        message: String,
        /// The rule.
        rule: String,
    },
    /// The caller's authority may not do this (a script's token).
    #[error("refused for this token: {rule}")]
    Denied {
        /// The rule (`tandem_core::control::AuthorityRefusal::rule`).
        rule: &'static str,
    },
    /// The control loop (or the simulator) cannot take it now; nothing
    /// was changed.
    #[error("{message}")]
    Unavailable {
        /// Why.
        message: &'static str,
    },
}

impl OperatorError {
    /// `field` breaking `rule`.
    #[must_use]
    pub fn invalid(field: &str, rule: &str) -> Self {
        Self::Invalid {
            field: field.to_owned(),
            rule: rule.to_owned(),
        }
    }

    /// A request the current state refuses, with the rule.
    #[must_use]
    pub fn conflict(message: impl Into<String>, rule: impl Into<String>) -> Self {
        Self::Conflict {
            message: message.into(),
            rule: rule.into(),
        }
    }
}

impl From<tandem_core::control::AuthorityRefusal> for OperatorError {
    fn from(e: tandem_core::control::AuthorityRefusal) -> Self {
        Self::Denied { rule: e.rule() }
    }
}

impl From<InboxError> for OperatorError {
    fn from(e: InboxError) -> Self {
        Self::Unavailable {
            message: match e {
                InboxError::Full => "the control loop is busy: try again",
                InboxError::Closed => "the control loop has stopped",
            },
        }
    }
}

impl From<tandem_core::params::ParamError> for OperatorError {
    fn from(e: tandem_core::params::ParamError) -> Self {
        Self::invalid(e.field, e.rule)
    }
}

impl From<tandem_core::protocol::trial::LabelError> for OperatorError {
    fn from(e: tandem_core::protocol::trial::LabelError) -> Self {
        Self::invalid(e.field, e.rule)
    }
}
