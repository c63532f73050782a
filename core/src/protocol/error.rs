//! The body of every refusal (4xx, 5xx): what went wrong in words, and the
//! field and the rule where there is one. `POST /api/experiments` adds the
//! run index ([`super::experiments::RunErrorBody`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `{"error": …, "field"?: …, "rule"?: …}`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct ErrorBody {
    /// What went wrong, in words (names the field where there is one).
    pub error: String,
    /// The offending field (or header), if one is to blame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<String>,
    /// The rule it broke, if there is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
}
