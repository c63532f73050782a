//! A batch run's log CSV, regenerated on demand. Runs are deterministic, so
//! rerunning the resolved inputs gives the very rows the worker computed;
//! keeping every run's ~2 MB log in memory would not scale to large batches.

use tandem_core::log_csv::LogWriter;
use tandem_core::params::Params;
use tandem_core::sim::{Scenario, SimError, run_scenario};

/// The log CSV (DESIGN §6) of one run, as `tandem sim --output` writes it.
///
/// # Errors
/// Invalid inputs (which a stored run never has).
pub fn run_log_csv(scenario: &Scenario, params: Params) -> Result<Vec<u8>, SimError> {
    // Writing into a Vec cannot fail.
    let Ok(mut writer) = LogWriter::new(Vec::with_capacity(1 << 20)) else {
        unreachable!("writing to memory")
    };
    run_scenario(scenario, params, |row, _| {
        let _ = writer.write_row(row);
    })?;
    Ok(writer.into_inner().unwrap_or_default())
}
