//! `tandem.ValidationError`: a refused input, worded as the server words
//! it. A `ValueError`, so `except ValueError` catches it; `.field`,
//! `.rule` and `.run` say what was refused without parsing the message.
//!
//! The words are the server's: a run of `tandem.sim` is refused as one run
//! of `POST /api/experiments` is (``invalid `params.k1`: must be finite
//! and > 0``), a run of `tandem.batch` with its index in front (`run 3:
//! …`), and `tandem.Controller`'s parameters as `PATCH /api/params`
//! refuses them (``invalid `k1`: …``). Field and rule come from
//! tandem-core (its `ParamError`, `ScenarioError` and `RunSpecError`) or
//! from serde (an unknown name, a wrong type), never written here.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use tandem_core::params::ParamError;
use tandem_core::sim::RunSpecError;

use crate::pyde::DeError;

create_exception!(
    tandem,
    ValidationError,
    PyValueError,
    "An input refused: `field` broke `rule` (in run `run` of a batch, else None). The message is the server's."
);

/// A refused input: where and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invalid {
    /// The run's index in a batch.
    pub run: Option<usize>,
    /// The field, by its place (`params.k1`, `scenario_overrides.lever_m`,
    /// `sensor_hz`; a bare name for a parameter set).
    pub field: String,
    /// The rule it broke, in words.
    pub rule: String,
}

/// The name inside the first `` `…` `` after `marker` in `message`.
fn quoted_after<'m>(message: &'m str, marker: &str) -> Option<&'m str> {
    let (_, rest) = message.split_once(marker)?;
    rest.split_once('`').map(|(name, _)| name)
}

impl Invalid {
    /// From serde's error at `path`, named as `POST /api/experiments`
    /// names it: the path (`params.k1`, `scenario_overrides.lever_m`), and
    /// for an unknown key the key itself (`wobble`), as the server does.
    #[must_use]
    pub fn from_serde(e: &serde_path_to_error::Error<DeError>) -> Self {
        let path = e.path().to_string();
        let rule = e.inner().0.clone();
        let path = if path == "." { String::new() } else { path };
        let field = match quoted_after(&rule, "unknown field `") {
            Some(name) if path.is_empty() || path.ends_with(name) => name.to_owned(),
            Some(name) => format!("{path}.{name}"),
            None => path,
        };
        Self {
            run: None,
            field,
            rule,
        }
    }

    /// The same, in run `k` of a batch.
    #[must_use]
    pub fn in_run(self, k: usize) -> Self {
        Self {
            run: Some(k),
            ..self
        }
    }

    /// The message: ``invalid `field`: rule``, after `run k: ` in a batch.
    #[must_use]
    pub fn message(&self) -> String {
        let what = format!("invalid `{}`: {}", self.field, self.rule);
        match self.run {
            Some(k) => format!("run {k}: {what}"),
            None => what,
        }
    }

    /// As the Python exception, with its `field`, `rule` and `run`.
    pub fn into_err(self, py: Python<'_>) -> PyErr {
        let err = ValidationError::new_err(self.message());
        let value = err.value(py);
        // Setting attributes on a fresh exception instance cannot fail.
        let _ = value.setattr("field", &self.field);
        let _ = value.setattr("rule", &self.rule);
        let _ = value.setattr("run", self.run);
        err
    }
}

impl From<RunSpecError> for Invalid {
    fn from(e: RunSpecError) -> Self {
        Self {
            run: None,
            field: e.field,
            rule: e.rule.to_owned(),
        }
    }
}

impl From<ParamError> for Invalid {
    fn from(e: ParamError) -> Self {
        Self {
            run: None,
            field: e.field.to_owned(),
            rule: e.rule.to_owned(),
        }
    }
}
