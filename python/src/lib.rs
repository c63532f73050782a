//! `tandem._native`: the compiled half of the Python package `tandem`
//! (python/tandem/ is the other: the public API, `Run`, the data frames).
//! Everything here is tandem-core, called: runs resolve with
//! `RunSpec::resolve` and run with `run_scenario` (the code of `tandem sim`
//! and `POST /api/experiments`), the controller is `admittance::Controller`
//! (what `tandem replay` steps), logs are read by `log_csv` and
//! `trial_log`. Nothing of the simulation or the controller is written
//! again here, so Python's results equal the CLI's bit for bit.
//!
//! ```python
//! import tandem
//! run = tandem.sim("arc", bap=False)
//! assert run.metrics["detached"]
//! run.log["v_x(m/s)"]          # numpy float64, one value per 2 ms tick
//! ```

mod batch;
mod controller;
mod errors;
mod frames;
mod population;
mod pyde;
mod run;
mod to_py;

use pyo3::prelude::*;
use tandem_core::params::Params;
use tandem_core::sim::{Scenario, ScenarioKind};

/// The paper's parameters (DESIGN §3), every DESIGN §6 name.
#[pyfunction]
fn default_params(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py::json_to_py(py, &Params::default())
}

/// The scenario `kind` ("translate" or "arc") before any override.
#[pyfunction]
fn default_scenario<'py>(py: Python<'py>, kind: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let kind: ScenarioKind = pyde::from_py(kind).map_err(|e| {
        errors::Invalid {
            field: "scenario".to_owned(),
            ..errors::Invalid::from_serde(&e)
        }
        .into_err(py)
    })?;
    to_py::json_to_py(py, &Scenario::new(kind))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ValidationError", py.get_type::<errors::ValidationError>())?;
    m.add("LOG_COLUMNS", run::log_columns().collect::<Vec<_>>())?;
    // A live trial's own columns, then what the links measured.
    m.add(
        "TRIAL_COLUMNS",
        tandem_core::trial::log::TRIAL_COLUMNS
            .iter()
            .chain(&tandem_core::trial::log::MEASURED_COLUMNS)
            .copied()
            .collect::<Vec<_>>(),
    )?;
    m.add_class::<controller::Controller>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(batch::run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(population::population, m)?)?;
    m.add_function(wrap_pyfunction!(population::population_summary, m)?)?;
    m.add_function(wrap_pyfunction!(frames::read_log_columns, m)?)?;
    m.add_function(wrap_pyfunction!(frames::read_trial_columns, m)?)?;
    m.add_function(wrap_pyfunction!(frames::read_trial_record, m)?)?;
    m.add_function(wrap_pyfunction!(default_params, m)?)?;
    m.add_function(wrap_pyfunction!(default_scenario, m)?)?;
    Ok(())
}
