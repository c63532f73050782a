//! `_native.population`: a population spec expanded by tandem-core's
//! `sim::population::expand` (the function `tandem population` and `POST
//! /api/experiments {"population": …}` call), its people run by the
//! batch's thread pool with the GIL released, and the table and summary of
//! `sim::population_table` handed over column by column: the CLI's CSV,
//! read back with round-trip parsing, is this table bit for bit.

use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use tandem_core::params::ParamsPatch;
use tandem_core::sim::population::{PopulationError, PopulationSpec, expand_range};
use tandem_core::sim::population_table::{Column, summarize, summarize_columns, table};

use crate::batch::{run_all, worker_count};
use crate::errors::Invalid;
use crate::pyde::{from_py, not_a_dict};
use crate::run::Inputs;
use crate::to_py::json_to_py;

impl From<PopulationError> for Invalid {
    fn from(e: PopulationError) -> Self {
        Self {
            run: None,
            field: e.field,
            rule: e.rule.to_owned(),
        }
    }
}

/// Reads a dict as `T`, naming a refused field with `prefix` in front.
fn read<T: serde::de::DeserializeOwned>(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    prefix: &str,
) -> PyResult<T> {
    from_py::<T>(obj).map_err(|e| {
        let mut invalid = Invalid::from_serde(&e);
        if !prefix.is_empty() {
            invalid.field = if invalid.field.is_empty() {
                prefix.to_owned()
            } else {
                format!("{prefix}.{}", invalid.field)
            };
        }
        invalid.into_err(py)
    })
}

/// `_native.population(spec, n, params, bap, workers, first)`: people
/// `first .. first + n` as `(columns,
/// summary)`, the columns a list of `(name, array)` (float64, int64 or
/// bool) in the table's order, the summary as `json.loads` reads its JSON.
///
/// # Errors
/// `ValidationError` naming the field (`draws.lever_m.uniform.lo`, `n`,
/// `params.k1`); `TypeError` for a spec that is not a dict; `ValueError`
/// for `workers` < 1; `RuntimeError` if a thread could not start.
#[pyfunction]
#[pyo3(signature = (spec, n, params = None, bap = None, workers = None, first = 0))]
pub fn population<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    n: usize,
    params: Option<&Bound<'py, PyAny>>,
    bap: Option<bool>,
    workers: Option<usize>,
    first: usize,
) -> PyResult<Bound<'py, PyTuple>> {
    if !spec.is_instance_of::<PyDict>() {
        return Err(not_a_dict("a population spec", spec));
    }
    let spec: PopulationSpec = read(py, spec, "")?;
    let params: ParamsPatch = match params {
        Some(p) if !p.is_none() => read(py, p, "params")?,
        _ => ParamsPatch::default(),
    };
    let people =
        expand_range(&spec, first, n, &params, bap).map_err(|e| Invalid::from(e).into_err(py))?;
    let inputs: Vec<Inputs> = people
        .iter()
        .map(|p| p.spec.resolve())
        .collect::<Result<_, _>>()
        .map_err(|e| Invalid::from(e).into_err(py))?;
    let workers = worker_count(workers, inputs.len())?;
    let outputs = py
        .detach(|| run_all(&inputs, workers, false))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let metrics: Vec<_> = outputs.into_iter().map(|o| o.metrics).collect();
    let columns = PyList::empty(py);
    for (name, column) in table(&people, &metrics) {
        let array = match column {
            Column::Float(v) => PyArray1::from_vec(py, v).into_any(),
            Column::Int(v) => PyArray1::from_vec(
                py,
                v.into_iter()
                    .map(|x| i64::try_from(x).unwrap_or(i64::MAX))
                    .collect::<Vec<i64>>(),
            )
            .into_any(),
            Column::Bool(v) => PyArray1::from_vec(py, v).into_any(),
        };
        columns.append((name, array))?;
    }
    let summary = summarize(&metrics).ok_or_else(|| PyValueError::new_err("no people"))?;
    PyTuple::new(py, [columns.into_any(), json_to_py(py, &summary)?])
}

/// `_native.population_summary(detached, energy_j, peak_force_n)`: the
/// summary of a table's columns (a table put together from chunks), by
/// the function `tandem population` summarises with.
///
/// # Errors
/// `ValueError` for empty columns or columns of unequal lengths.
#[pyfunction]
// PyO3 extracts a Python list into an owned Vec; a slice cannot be extracted.
#[allow(clippy::needless_pass_by_value)]
pub fn population_summary<'py>(
    py: Python<'py>,
    detached: Vec<bool>,
    energy_j: Vec<f64>,
    peak_force_n: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let summary = summarize_columns(&detached, &energy_j, &peak_force_n)
        .ok_or_else(|| PyValueError::new_err("the columns must be non-empty and of one length"))?;
    json_to_py(py, &summary)
}
