//! `/api/experiments` (issue 7): a batch of simulated runs, its progress
//! and metrics, and the 422 body that names the run and the field.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use crate::sim::{Metrics, RunSpec};

/// The body of `POST /api/experiments`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchRequest {
    /// The runs, in order; results are reported by index.
    pub runs: Vec<RunSpec>,
}

/// The 202 reply of `POST /api/experiments`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct BatchAccepted {
    /// The batch id (`GET /api/experiments/{id}`).
    pub id: String,
}

/// The 422 of `POST /api/experiments`: the error body plus the run index.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct RunErrorBody {
    /// What went wrong, in words.
    pub error: String,
    /// Index of the offending run; `null` when the batch itself is wrong.
    pub run: Option<usize>,
    /// The field, inside the run (`params.k1`).
    pub field: String,
    /// The rule it broke.
    pub rule: String,
}

/// Where a batch stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum BatchStatus {
    /// Runs are queued or executing.
    Running,
    /// Every run finished.
    Done,
    /// A run could not execute (see its error).
    Failed,
    /// Cancelled by `DELETE`; finished runs keep their results.
    Cancelled,
}

/// One finished run in a report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RunResult {
    /// Index of the run in the batch.
    pub run: usize,
    /// Its metrics (DESIGN §7 keys).
    pub metrics: Metrics,
}

/// The body of `GET` and `DELETE /api/experiments/{id}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BatchReport {
    /// The batch id.
    pub id: String,
    /// Where it stands.
    pub status: BatchStatus,
    /// Runs finished.
    pub done: usize,
    /// Runs in the batch.
    pub total: usize,
    /// Finished runs in index order.
    pub results: Vec<RunResult>,
    /// Runs that failed, with the reason (absent when none did).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<RunFailure>,
}

/// A run that could not execute.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct RunFailure {
    /// Index of the run.
    pub run: usize,
    /// Why.
    pub error: String,
}
