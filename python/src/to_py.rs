//! Rust values to Python through their JSON text: what `tandem sim` prints
//! (`serde_json::to_string`) is what Python reads, with Python's own
//! `json.loads`. So `tandem.sim(...).metrics` is, key for key, in order,
//! and bit for bit, `json.loads` of the CLI's stdout: floats in their
//! shortest exact form read back to the same f64, a non-finite float is
//! JSON's `null` (`None`), integers are `int`. The metrics of a run are a
//! few dozen numbers, so the text costs microseconds against a run's
//! milliseconds; the controller's per-tick dict is built directly
//! ([`crate::controller`]).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::Serialize;

/// `value`'s JSON form as Python objects, via `json.loads`.
///
/// # Errors
/// `value` does not serialise (no Tandem type fails), or Python fails.
pub fn json_to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
