//! The plausibility gate's limits (DESIGN §8): the `[go1.plausibility]`
//! table, with the reason for each default in `docs/hardware.md`.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Limits of the gate: the `[go1.plausibility]` table of `tandem.toml`.
/// The pressures are in the sensor's own units (DESIGN §4): at rest the
/// chambers read ≈ 1110–1170 and p_v ≈ 300 with the vacuum on, p_v ≥ 500
/// (the stand-in cup: 800) once it is lost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PlausibilityConfig {
    /// Lowest chamber pressure p_1..p_4 the sensor reads.
    pub chamber_pressure_min: f64,
    /// Highest chamber pressure.
    pub chamber_pressure_max: f64,
    /// Lowest vacuum pressure p_v.
    pub vacuum_pressure_min: f64,
    /// Highest vacuum pressure (above ambient is no vacuum at all).
    pub vacuum_pressure_max: f64,
    /// |f_i| ≤ this (N): beyond what the cup can hold or bear.
    pub chamber_force_max_n: f64,
    /// |Δf_i| between consecutive samples (N).
    pub chamber_force_jump_n: f64,
    /// |Δf_x|, |Δf_y| of u_h between consecutive samples (N).
    pub force_jump_n: f64,
    /// |Δτ_z| of u_h between consecutive samples (N·m).
    pub torque_jump_nm: f64,
    /// |Δp_v| between consecutive samples (pressure units).
    pub vacuum_jump: f64,
    /// This many rejected samples in a row halt the loop (3 = 300 ms at
    /// 10 Hz, the sensor's stale limit).
    pub halt_after_rejections: u32,
}

impl Default for PlausibilityConfig {
    fn default() -> Self {
        Self {
            chamber_pressure_min: 700.0,
            chamber_pressure_max: 1600.0,
            vacuum_pressure_min: 0.0,
            vacuum_pressure_max: 1200.0,
            chamber_force_max_n: 150.0,
            chamber_force_jump_n: 10.0,
            force_jump_n: 5.0,
            torque_jump_nm: 0.5,
            vacuum_jump: 50.0,
            halt_after_rejections: 3,
        }
    }
}

/// A gate setting that breaks its rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("{field}: {rule}")]
pub struct PlausibilityConfigError {
    /// The setting's name.
    pub field: &'static str,
    /// The rule, in words.
    pub rule: &'static str,
}

impl PlausibilityConfig {
    /// Checks every rule.
    ///
    /// # Errors
    /// The first setting that breaks its rule.
    pub fn validate(&self) -> Result<(), PlausibilityConfigError> {
        let err = |field, rule| Err(PlausibilityConfigError { field, rule });
        let ranges = [
            (
                "chamber_pressure_min",
                self.chamber_pressure_min,
                self.chamber_pressure_max,
            ),
            (
                "vacuum_pressure_min",
                self.vacuum_pressure_min,
                self.vacuum_pressure_max,
            ),
        ];
        for (field, lo, hi) in ranges {
            if !(lo.is_finite() && hi.is_finite()) {
                return err(field, "the range must be finite");
            }
            if lo >= hi {
                return err(field, "must be below its _max");
            }
        }
        let positive = [
            ("chamber_force_max_n", self.chamber_force_max_n),
            ("chamber_force_jump_n", self.chamber_force_jump_n),
            ("force_jump_n", self.force_jump_n),
            ("torque_jump_nm", self.torque_jump_nm),
            ("vacuum_jump", self.vacuum_jump),
        ];
        for (field, x) in positive {
            if !(x.is_finite() && x > 0.0) {
                return err(field, "must be finite and > 0");
            }
        }
        if !(1..=100).contains(&self.halt_after_rejections) {
            return err("halt_after_rejections", "must be within 1..=100");
        }
        Ok(())
    }
}
