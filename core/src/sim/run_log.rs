//! One run written as its log CSV (DESIGN §6) while it runs: what `tandem
//! sim --output` writes, and what a batch run's download regenerates. The
//! rows go straight to the writer, so a 3600 s run (~0.7 GB of CSV) is
//! never held in memory. Pure: the caller opens the file or the socket.

use std::io::Write;

use thiserror::Error;

use super::metrics::Metrics;
use super::run::{SimError, run_scenario};
use super::scenario::Scenario;
use crate::logs::format::LogWriter;
use crate::params::Params;

/// Why a run's log could not be written.
#[derive(Debug, Error)]
pub enum RunLogError {
    /// Invalid inputs: nothing ran and nothing was written.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The writer failed.
    #[error("writing the log: {0}")]
    Io(#[from] std::io::Error),
}

/// Runs `scenario` with `params`, writing the header and one line per tick
/// to `out`; returns the flushed writer and the run's metrics. After the
/// first write error the run still ends (`run_scenario` has no early exit)
/// but nothing more is written, and that error is returned.
///
/// # Errors
/// Invalid inputs (checked before the header is written), or the first
/// write error.
pub fn write_run_log<W: Write>(
    scenario: &Scenario,
    params: Params,
    out: W,
) -> Result<(W, Metrics), RunLogError> {
    // Validate first, so refused inputs leave `out` untouched.
    params.validate().map_err(SimError::from)?;
    scenario.validate().map_err(SimError::from)?;
    let mut writer = LogWriter::new(out)?;
    let mut failed = None;
    let metrics = run_scenario(scenario, params, |row, _| {
        if failed.is_none()
            && let Err(e) = writer.write_row(row)
        {
            failed = Some(e);
        }
    })?;
    match failed {
        Some(e) => Err(e.into()),
        None => Ok((writer.into_inner()?, metrics)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{ScenarioKind, run_scenario_rows};

    #[test]
    fn writes_the_rows_of_the_run_and_returns_its_metrics() {
        let scenario = Scenario {
            duration_s: 0.1,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let (bytes, metrics) =
            write_run_log(&scenario, Params::default(), Vec::new()).expect("valid");
        let (rows, expected) = run_scenario_rows(&scenario, Params::default()).expect("valid");
        assert_eq!(metrics, expected);
        let mut want = LogWriter::new(Vec::new()).expect("header");
        for row in &rows {
            want.write_row(row).expect("row");
        }
        assert_eq!(bytes, want.into_inner().expect("flush"));
    }

    #[test]
    fn invalid_inputs_write_nothing() {
        let bad = Params {
            k1: -1.0,
            ..Params::default()
        };
        let mut out = Vec::new();
        let e = write_run_log(&Scenario::default(), bad, &mut out).expect_err("invalid");
        assert!(matches!(e, RunLogError::Sim(SimError::Params(_))), "{e}");
        assert!(out.is_empty());
    }
}
