//! `/api/experiments`: a batch of simulated runs, its progress
//! and metrics, and the 422 body that names the run and the field.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::params::ParamsPatch;
pub use crate::sim::population::{PersonDraws, PopulationSpec};
pub use crate::sim::population_table::PopulationSummary;
pub use crate::sim::{Metrics, RunSpec};

/// The body of `POST /api/experiments`: either `runs`, or a `population`
/// with `n`, expanded by `sim::population::expand` into one run
/// per person (as `tandem population` expands it), with `params` and `bap`
/// for every person.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BatchRequest {
    /// The runs, in order; results are reported by index.
    #[serde(default)]
    pub runs: Vec<RunSpec>,
    /// A population spec, instead of `runs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationSpec>,
    /// With `population`: how many people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n: Option<usize>,
    /// With `population`: parameter overrides for everyone (`--params`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub params: Option<ParamsPatch>,
    /// With `population`: the barrier on or off for everyone (`--bap`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bap: Option<bool>,
}

/// A population batch's own part of its report: who was drawn (run k is
/// person k) and, once every run is done, the summary `tandem population`
/// prints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PopulationReport {
    /// Each person's values of the drawable fields, in run order.
    pub people: Vec<PersonDraws>,
    /// The summary; `null` until every run is done.
    pub summary: Option<PopulationSummary>,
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
    /// For a batch submitted as a `population`: its people and summary.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub population: Option<PopulationReport>,
}

/// A run that could not execute.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct RunFailure {
    /// Index of the run.
    pub run: usize,
    /// Why.
    pub error: String,
}
