//! Scripted experiment batches (`/api/experiments`): the store and worker
//! pool, and the regeneration of a run's log CSV.

mod log;
mod store;

pub use log::{RunLogError, write_run_log};
pub use store::{
    BatchError, BatchReport, BatchStatus, ExperimentStore, MAX_RUNS_PER_BATCH, RETAINED_BATCHES,
    RunFailure, RunResult,
};
