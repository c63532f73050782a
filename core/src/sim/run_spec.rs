//! One run of an experiment batch (`POST /api/experiments`): a scenario kind
//! with scenario and parameter overrides, resolved exactly as `tandem sim`
//! resolves its file and flags, so a batch run and the CLI give the same
//! inputs — and, the run being deterministic, the same metrics bit for bit.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::scenario::{Scenario, ScenarioKind, ScenarioPatch};
use crate::params::{DampingMode, Params, ParamsPatch};

/// A run as a script writes it; every field but `scenario` optional.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Which experiment.
    pub scenario: ScenarioKind,
    /// Scenario-file keys laid over the kind's defaults (DESIGN §7).
    #[serde(default)]
    pub scenario_overrides: ScenarioPatch,
    /// Parameter overrides laid over the paper's defaults (DESIGN §6).
    #[serde(default)]
    pub params: ParamsPatch,
    /// BAP on or off (wins over `params.bap`), like `--bap`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bap: Option<bool>,
    /// Damping mode (wins over `params.damping_mode`), like `--damping`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_mode: Option<DampingMode>,
    /// Sensor rate in Hz (wins over the overrides), like `--sensor-hz`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_hz: Option<f64>,
    /// Run length in s (wins over the overrides), like `--duration`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
}

/// A run whose resolved inputs break a rule: the field is named with its
/// place in the run (`params.k1`, `scenario_overrides.lever_m`, `sensor_hz`).
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("`{field}` {rule}")]
pub struct RunSpecError {
    /// Path of the offending field inside the run.
    pub field: String,
    /// The rule it broke.
    pub rule: &'static str,
}

impl RunSpec {
    /// A run of `kind` with nothing overridden.
    #[must_use]
    pub fn new(kind: ScenarioKind) -> Self {
        Self {
            scenario: kind,
            scenario_overrides: ScenarioPatch::default(),
            params: ParamsPatch::default(),
            bap: None,
            damping_mode: None,
            sensor_hz: None,
            duration_s: None,
        }
    }

    /// The validated scenario and parameters this run stands for: defaults,
    /// then the overrides, then the top-level switches (the order of
    /// `tandem sim`: file, then flags).
    ///
    /// # Errors
    /// The first field whose resolved value breaks its rule.
    pub fn resolve(&self) -> Result<(Scenario, Params), RunSpecError> {
        let mut scenario = Scenario::new(self.scenario).patched(&self.scenario_overrides);
        if let Some(hz) = self.sensor_hz {
            scenario.sensor_hz = hz;
        }
        if let Some(s) = self.duration_s {
            scenario.duration_s = s;
        }
        scenario.validate().map_err(|e| {
            let top = (e.field == "sensor_hz" && self.sensor_hz.is_some())
                || (e.field == "duration_s" && self.duration_s.is_some());
            RunSpecError {
                field: if top {
                    e.field.to_owned()
                } else {
                    format!("scenario_overrides.{}", e.field)
                },
                rule: e.rule,
            }
        })?;
        let mut params = Params::default().patched(&self.params);
        if let Some(bap) = self.bap {
            params.bap = bap;
        }
        if let Some(mode) = self.damping_mode {
            params.damping_mode = mode;
        }
        params.validate().map_err(|e| RunSpecError {
            field: format!("params.{}", e.field),
            rule: e.rule,
        })?;
        Ok((scenario, params))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolves_like_the_cli_order() {
        let spec: RunSpec = serde_json::from_str(
            r#"{"scenario": "arc", "scenario_overrides": {"sensor_hz": 50, "lever_m": 0.7},
                "params": {"bap": true, "k2": 2}, "bap": false, "sensor_hz": 500, "duration_s": 3}"#,
        )
        .expect("valid json");
        let (scenario, params) = spec.resolve().expect("valid");
        assert_eq!(scenario.kind, ScenarioKind::Arc);
        assert_eq!(
            scenario.sensor_hz, 500.0,
            "top level wins, like --sensor-hz"
        );
        assert_eq!(scenario.lever_m, 0.7);
        assert_eq!(scenario.duration_s, 3.0);
        assert!(!params.bap, "top-level bap wins, like --bap");
        assert_eq!(params.k2, 2.0);
    }

    #[test]
    fn errors_name_the_field_with_its_place() {
        let bad = |json: &str| {
            serde_json::from_str::<RunSpec>(json)
                .expect("valid json")
                .resolve()
                .expect_err("invalid")
        };
        assert_eq!(
            bad(r#"{"scenario": "translate", "params": {"mass_xy": -1}}"#).field,
            "params.mass_xy"
        );
        assert_eq!(
            bad(r#"{"scenario": "translate", "sensor_hz": 0}"#).field,
            "sensor_hz"
        );
        let e = bad(r#"{"scenario": "arc", "scenario_overrides": {"sensor_hz": -5}}"#);
        assert_eq!(e.field, "scenario_overrides.sensor_hz");
        assert!(serde_json::from_str::<RunSpec>(r#"{"scenario": "walk"}"#).is_err());
        assert!(serde_json::from_str::<RunSpec>(r#"{"scenario": "arc", "speed": 1}"#).is_err());
        assert!(
            serde_json::from_str::<RunSpec>(r#"{"bap": true}"#).is_err(),
            "scenario required"
        );
    }
}
