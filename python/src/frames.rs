//! Logs and trials read from disk for `tandem.read_log` and
//! `tandem.read_trial`, column by column, by tandem-core's readers (so with
//! their rules and their errors, which name the row and the column): the
//! DESIGN §6 columns by [`read_log_columns`] (what `tandem replay` reads
//! its input with), a live trial's own ten by [`read_trial_log`] (what
//! `tandem replay --trial` reads), its `NAME.trial.json` as the
//! [`TrialRecord`] the server wrote. The data frames are made in Python
//! (`tandem/_frames.py`).

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use tandem_core::logs::format::{LogColumns, read_log_columns as core_read_log_columns};
use tandem_core::trial::log::{
    MEASURED_COLUMNS, TRIAL_COLUMNS, TrialInputRow, read_trial_log, verdict_text,
};
use tandem_core::trial::record::TrialRecord;
use tandem_core::trial::recording::fault_text;

use crate::to_py::json_to_py;

fn bad_file(path: &std::path::Path, e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{}: {e}", path.display()))
}

/// Names and float64 arrays (moved, not copied) of a log's columns.
fn to_lists(py: Python<'_>, log: LogColumns) -> PyResult<(Bound<'_, PyList>, Bound<'_, PyList>)> {
    let names = PyList::new(py, &log.names)?;
    let columns = PyList::empty(py);
    for column in log.columns {
        columns.append(PyArray1::from_vec(py, column))?;
    }
    Ok((names, columns))
}

/// `_native.read_log_columns(path)`: `(names, arrays)` of the log CSV's
/// DESIGN §6 columns (the authors' 18, then Tandem's 6 where present).
///
/// # Errors
/// `OSError` for an unreadable file; `ValueError` naming the file and the
/// missing column or the bad row and column.
#[pyfunction]
#[allow(
    clippy::needless_pass_by_value,
    reason = "PyO3 hands arguments over owned"
)]
pub fn read_log_columns<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(Bound<'py, PyList>, Bound<'py, PyList>)> {
    let bytes = std::fs::read(&path)?;
    let log = core_read_log_columns(&bytes).map_err(|e| bad_file(&path, e))?;
    to_lists(py, log)
}

fn int64(path: &std::path::Path, column: &str, values: &[u64]) -> PyResult<Vec<i64>> {
    values
        .iter()
        .map(|&v| {
            i64::try_from(v).map_err(|_| bad_file(path, format!("`{column}` = {v} exceeds int64")))
        })
        .collect()
}

/// `_native.read_trial_columns(path)`: `(names, columns)` of a live
/// trial's CSV: its DESIGN §6 columns as float64 arrays, then its own ten
/// (docs/trials.md): `seq`, `params_seq`, `skipped` as int64 arrays,
/// `sample_fresh`, `cup_detached` as bool arrays, `mode`, `verdict`,
/// `sensor_link`, `robot_link` as lists of their wire names and `fault` as
/// a list of names or None; then the five measured columns as float64
/// (`robot_v_x(m/s)` … `state_age(sec)`, NaN where unknown).
///
/// # Errors
/// `OSError` for an unreadable file; `ValueError` naming the file and the
/// missing column or the bad row and column.
#[pyfunction]
#[allow(
    clippy::needless_pass_by_value,
    reason = "PyO3 hands arguments over owned"
)]
pub fn read_trial_columns<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(Bound<'py, PyList>, Bound<'py, PyList>)> {
    let bytes = std::fs::read(&path)?;
    let log = core_read_log_columns(&bytes).map_err(|e| bad_file(&path, e))?;
    let trial = read_trial_log(bytes.as_slice()).map_err(|e| bad_file(&path, e))?;
    if log.columns.first().map_or(0, Vec::len) != trial.rows.len() {
        return Err(bad_file(
            &path,
            "the trial's own columns and its DESIGN §6 columns differ in rows",
        ));
    }
    let (names, columns) = to_lists(py, log)?;
    let rows = &trial.rows;
    for name in TRIAL_COLUMNS {
        names.append(name)?;
        let ints = |f: fn(&TrialInputRow) -> u64| {
            let values: Vec<u64> = rows.iter().map(f).collect();
            int64(&path, name, &values).map(|v| PyArray1::from_vec(py, v).into_any())
        };
        let flags = |f: fn(&TrialInputRow) -> bool| {
            PyArray1::from_vec(py, rows.iter().map(f).collect::<Vec<bool>>()).into_any()
        };
        let texts = |f: fn(&TrialInputRow) -> &'static str| {
            PyList::new(py, rows.iter().map(f)).map(Bound::into_any)
        };
        let column = match name {
            "seq" => ints(|r| r.seq)?,
            "params_seq" => ints(|r| r.params_seq)?,
            "skipped" => ints(|r| r.skipped)?,
            "sample_fresh" => flags(|r| r.sample_fresh),
            "cup_detached" => flags(|r| r.cup_detached),
            "mode" => texts(|r| r.mode.as_str())?,
            "verdict" => texts(|r| verdict_text(r.verdict))?,
            "sensor_link" => texts(|r| r.sensor_link.as_str())?,
            "robot_link" => texts(|r| r.robot_link.as_str())?,
            "fault" => PyList::new(
                py,
                rows.iter().map(|r| r.fault.map(|f| fault_text(Some(f)))),
            )?
            .into_any(),
            other => return Err(bad_file(&path, format!("unknown trial column `{other}`"))),
        };
        columns.append(column)?;
    }
    // What the links measured, float64 (an age not yet known, or a trial
    // logged before the columns existed, reads NaN).
    for (j, name) in MEASURED_COLUMNS.into_iter().enumerate() {
        names.append(name)?;
        let values: Vec<f64> = rows
            .iter()
            .map(|r| match j {
                0..=2 => r.robot_velocity[j],
                3 => r.sample_age_s.unwrap_or(f64::NAN),
                _ => r.state_age_s.unwrap_or(f64::NAN),
            })
            .collect();
        columns.append(PyArray1::from_vec(py, values).into_any())?;
    }
    Ok((names, columns))
}

/// `_native.read_trial_record(path)`: `NAME.trial.json` read as the
/// server's [`TrialRecord`] (every key checked, as the dashboard and
/// `tandem replay --trial` read it), as `json.loads` gives it.
///
/// # Errors
/// `OSError` for an unreadable file; `ValueError` naming the file for one
/// that is not a trial record.
#[pyfunction]
#[allow(
    clippy::needless_pass_by_value,
    reason = "PyO3 hands arguments over owned"
)]
pub fn read_trial_record(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    let text = std::fs::read_to_string(&path)?;
    let record: TrialRecord = serde_json::from_str(&text).map_err(|e| bad_file(&path, e))?;
    json_to_py(py, &record)
}
