//! Scripted experiment batches (`/api/experiments`): the store and worker
//! pool. A run's log CSV is regenerated on demand by core's
//! [`write_run_log`], the one `tandem sim --output` writes with: runs are
//! deterministic, so rerunning the resolved inputs gives the very rows the
//! worker computed, and nothing per run is kept but its inputs.

mod store;

pub use store::{
    BatchError, BatchReport, BatchStatus, ExperimentStore, MAX_RUNS_PER_BATCH, RETAINED_BATCHES,
    RunFailure, RunResult,
};
pub use tandem_core::sim::{RunLogError, write_run_log};
