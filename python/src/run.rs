//! One simulated run, as `tandem sim` runs it: the spec resolved by
//! tandem-core's [`RunSpec::resolve`] (the experiments API's and the CLI's
//! one resolution), then [`run_scenario`] with the log's columns gathered
//! from each row's [`LogRow::values`], the very numbers `tandem sim
//! --output` prints (shortest exact form), so the CSV read back equals
//! them bit for bit.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use tandem_core::logs::format::{AUTHORS_COLUMNS, LogRow, TANDEM_COLUMNS};
use tandem_core::params::Params;
use tandem_core::sim::{Metrics, RunSpec, Scenario, SimError, run_scenario, tick_count};

use crate::errors::Invalid;
use crate::pyde::{from_py, not_a_dict};
use crate::to_py::json_to_py;

/// The log's columns, in order: DESIGN §6's authors' 18, then Tandem's 6.
pub fn log_columns() -> impl Iterator<Item = &'static str> {
    AUTHORS_COLUMNS.iter().chain(&TANDEM_COLUMNS).copied()
}

/// A run's resolved inputs.
pub type Inputs = (Scenario, Params);

/// Reads a run in the JSON form of `POST /api/experiments` (`scenario`,
/// `scenario_overrides`, `params`, `bap`, `damping_mode`, `sensor_hz`,
/// `duration_s`) and resolves it.
///
/// # Errors
/// `TypeError` if `spec` is not a dict; [`Invalid`] for a field serde or
/// validation refuses.
pub fn resolve(spec: &Bound<'_, PyAny>) -> PyResult<Result<Inputs, Invalid>> {
    if !spec.is_instance_of::<pyo3::types::PyDict>() {
        return Err(not_a_dict("a run", spec));
    }
    Ok(from_py::<RunSpec>(spec)
        .map_err(|e| Invalid::from_serde(&e))
        .and_then(|s| s.resolve().map_err(Invalid::from)))
}

/// What a run produced, before Python sees it.
#[derive(Debug)]
pub struct Output {
    /// Its metrics.
    pub metrics: Metrics,
    /// The log, one vector per column of [`log_columns`]; `None` when the
    /// log was not kept.
    pub columns: Option<Vec<Vec<f64>>>,
}

/// Runs resolved inputs. Pure Rust: called without the GIL.
///
/// # Errors
/// Only for inputs [`resolve`] did not check (none).
pub fn execute(inputs: &Inputs, keep_log: bool) -> Result<Output, SimError> {
    let (scenario, params) = inputs;
    if !keep_log {
        let metrics = run_scenario(scenario, *params, |_, _| {})?;
        return Ok(Output {
            metrics,
            columns: None,
        });
    }
    let ticks = usize::try_from(tick_count(scenario)).unwrap_or(0);
    let mut columns: Vec<Vec<f64>> = log_columns().map(|_| Vec::with_capacity(ticks)).collect();
    let metrics = run_scenario(scenario, *params, |row: &LogRow, _| {
        for (column, value) in columns.iter_mut().zip(row.values()) {
            column.push(value);
        }
    })?;
    Ok(Output {
        metrics,
        columns: Some(columns),
    })
}

/// The Python form of a run: `(metrics, columns, scenario, params)`, the
/// first and the last two as `json.loads` reads their JSON, the columns a
/// list of float64 arrays (or `None`), moved, not copied.
///
/// # Errors
/// Python fails to build an object.
pub fn to_python<'py>(
    py: Python<'py>,
    inputs: &Inputs,
    output: Output,
) -> PyResult<Bound<'py, PyTuple>> {
    let columns = match output.columns {
        Some(columns) => {
            let list = PyList::empty(py);
            for column in columns {
                list.append(PyArray1::from_vec(py, column))?;
            }
            list.into_any()
        }
        None => py.None().into_bound(py),
    };
    PyTuple::new(
        py,
        [
            json_to_py(py, &output.metrics)?,
            columns,
            json_to_py(py, &inputs.0)?,
            json_to_py(py, &inputs.1)?,
        ],
    )
}

/// `_native.run(spec, keep_log)`: one run, the GIL released while it runs.
///
/// # Errors
/// `ValidationError` naming the field, `TypeError` for a spec that is not
/// a dict.
#[pyfunction]
#[pyo3(signature = (spec, keep_log = true))]
pub fn run<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    keep_log: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let inputs = resolve(spec)?.map_err(|e| e.into_err(py))?;
    let output = py
        .detach(|| execute(&inputs, keep_log))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    to_python(py, &inputs, output)
}
