//! A batch run's log CSV, regenerated on demand and written as it is made.
//! Runs are deterministic, so rerunning the resolved inputs gives the very
//! rows the worker computed; nothing per run is kept but its inputs. The
//! rows go straight to the writer — a download's chunked body (issue 11:
//! a 3600 s run is ~0.7 GB of CSV, once built whole in memory per request).

use std::io::Write;

use tandem_core::log_csv::LogWriter;
use tandem_core::params::Params;
use tandem_core::sim::{Scenario, SimError, run_scenario};
use thiserror::Error;

/// Why a run's log could not be written.
#[derive(Debug, Error)]
pub enum RunLogError {
    /// Invalid inputs (which a stored run never has).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The writer failed (the client went away).
    #[error("writing the log: {0}")]
    Io(#[from] std::io::Error),
}

/// Writes the log CSV (DESIGN §6) of one run to `out`, as `tandem sim
/// --output` writes it. After the first write error the run still ends
/// (`run_scenario` has no early exit) but writes nothing more.
///
/// # Errors
/// The first write error, or invalid inputs.
pub fn write_run_log<W: Write>(
    scenario: &Scenario,
    params: Params,
    out: W,
) -> Result<W, RunLogError> {
    let mut writer = LogWriter::new(out)?;
    let mut failed = None;
    run_scenario(scenario, params, |row, _| {
        if failed.is_none()
            && let Err(e) = writer.write_row(row)
        {
            failed = Some(e);
        }
    })?;
    match failed {
        Some(e) => Err(e.into()),
        None => Ok(writer.into_inner()?),
    }
}
