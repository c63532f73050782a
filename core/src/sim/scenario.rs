//! Scenario files (DESIGN §7): the two scripted experiments of the paper §V
//! and every constant of the simulated world, as a flat JSON object whose
//! keys are all optional, laid over the defaults of the chosen kind and
//! validated as a whole. Unknown keys are errors.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::person::PersonModel;
use crate::go1::{VX_MAX_M_PER_S, VX_MIN_M_PER_S, VY_MAX_M_PER_S, YAW_SPEED_MAX_RAD_PER_S};

/// Which scripted experiment the person performs (paper §V).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum ScenarioKind {
    /// Move the object `distance_m` along the robot's initial x axis, then hold.
    #[default]
    Translate,
    /// Carry the object `angle_deg` around the robot (counter-clockwise for
    /// a positive angle), then hold.
    Arc,
}

impl ScenarioKind {
    /// The wire name ("translate" | "arc").
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Translate => "translate",
            Self::Arc => "arc",
        }
    }
}

impl std::str::FromStr for ScenarioKind {
    type Err = ScenarioError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "translate" => Ok(Self::Translate),
            "arc" => Ok(Self::Arc),
            _ => Err(ScenarioError {
                field: "scenario",
                rule: "must be one of \"translate\", \"arc\"",
            }),
        }
    }
}

/// A scenario value that broke its rule (fixed strings: no allocation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("invalid scenario `{field}`: {rule}")]
pub struct ScenarioError {
    /// The JSON key of the offending value.
    pub field: &'static str,
    /// The rule it broke, in words.
    pub rule: &'static str,
}

/// Why a scenario document was refused.
#[derive(Debug, Error)]
pub enum ScenarioParseError {
    /// Not JSON, an unknown key, or a value of the wrong type.
    #[error("malformed scenario: {0}")]
    Json(#[source] serde_json::Error),
    /// Well-formed, but a value breaks its rule.
    #[error(transparent)]
    Invalid(ScenarioError),
}

/// One complete, validated-on-use scenario: the person's script and every
/// model constant of the world (SI units; names carry them). See
/// `docs/simulation.md` for the reason behind each default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Which experiment.
    pub kind: ScenarioKind,
    /// Translate: signed distance (m) the hand moves along the robot's
    /// initial x axis (positive: away from the robot).
    pub distance_m: f64,
    /// Arc: signed angle (°) the hand travels around the robot's initial
    /// position (positive: counter-clockwise, to the robot's left).
    pub angle_deg: f64,
    /// Duration (s) of the hand's minimum-jerk move.
    pub move_time_s: f64,
    /// Time (s) the hand waits before it starts to move.
    pub start_delay_s: f64,
    /// Length (s) of the run.
    pub duration_s: f64,
    /// Arm stiffness K (N/m) pulling the object end toward the hand reference.
    pub person_stiffness_n_per_m: f64,
    /// Arm damping D (N·s/m) on the velocity error of the object end.
    pub person_damping_ns_per_m: f64,
    /// Distance (m) from the cup to the person's end of the object.
    pub lever_m: f64,
    /// Distance (m) from the robot's CoM to the cup along body x (p_bs,x).
    pub cup_offset_m: f64,
    /// Pitch moment (N·m) the object's weight puts on the cup, nose down:
    /// tension on the upper chambers P3, P4, compression on the lower P1, P2.
    pub cup_pitch_moment_nm: f64,
    /// Chamber force (N) below which the vacuum lets go: the physical limit,
    /// which the controller's `f_min` estimates (paper: −48 N).
    pub detach_force_n: f64,
    /// Time constant (s) of the robot's first-order velocity tracking (0: none).
    pub robot_lag_s: f64,
    /// Largest forward body velocity (m/s) the gait delivers.
    pub robot_vx_max_m_per_s: f64,
    /// Largest backward body velocity (m/s, a positive number).
    pub robot_vx_back_max_m_per_s: f64,
    /// Largest lateral body velocity (m/s) either way.
    pub robot_vy_max_m_per_s: f64,
    /// Largest yaw rate (rad/s) either way.
    pub robot_yaw_rate_max_rad_per_s: f64,
    /// Largest translational acceleration (m/s²) per axis.
    pub robot_accel_max_m_per_s2: f64,
    /// Largest yaw acceleration (rad/s²).
    pub robot_yaw_accel_max_rad_per_s2: f64,
    /// Rate (Hz) at which the cup's forces are sampled; held between samples.
    pub sensor_hz: f64,
    /// Dead-zone (N) of each chamber force: readings within ±this are 0
    /// (the firmware's ±5 pressure units are ±2.09 N with c = 0.4172).
    pub sensor_dead_zone_n: f64,
    /// Which person-and-cup model: `"arm"` (DESIGN §7, the
    /// default) or `"damped_end"`.
    #[serde(default)]
    pub person_model: PersonModel,
    /// `damped_end` only: chamber force (N) per radian between the bar and
    /// the robot's heading (the stiff cup, ~1.5 kN/rad).
    #[serde(default = "default_cup_yaw_stiffness")]
    pub cup_yaw_stiffness_n_per_rad: f64,
    /// σ (N) of noise added to each chamber of each sample (the
    /// predictive barrier's robustness study; 0: none).
    #[serde(default)]
    pub sensor_noise_n: f64,
    /// Delay (s) from a sample's instant to its delivery to the controller,
    /// unknown to it (the predictive barrier's robustness study; 0: none).
    #[serde(default)]
    pub sensor_latency_s: f64,
}

/// The stiff cup: the chambers move ~1.5 kN per radian of heading.
pub const DEFAULT_CUP_YAW_STIFFNESS_N_PER_RAD: f64 = 1500.0;

fn default_cup_yaw_stiffness() -> f64 {
    DEFAULT_CUP_YAW_STIFFNESS_N_PER_RAD
}

impl Scenario {
    /// The defaults of `kind`: the paper's experiments as simulated (the
    /// constants and their reasons are in `docs/simulation.md`).
    #[must_use]
    pub fn new(kind: ScenarioKind) -> Self {
        // (move, wait, arm stiffness, arm damping): a firm pull for the
        // translation, a relaxed arm leading the arc (docs/simulation.md).
        let (move_time_s, start_delay_s, stiffness, damping) = match kind {
            ScenarioKind::Translate => (4.0, 0.5, 150.0, 20.0),
            ScenarioKind::Arc => (3.0, 4.0, 20.0, 6.0),
        };
        Self {
            kind,
            distance_m: 1.0,
            angle_deg: 90.0,
            move_time_s,
            start_delay_s,
            duration_s: 12.0,
            person_stiffness_n_per_m: stiffness,
            person_damping_ns_per_m: damping,
            lever_m: 0.6,
            cup_offset_m: 0.33,
            cup_pitch_moment_nm: 0.15,
            detach_force_n: -48.0,
            robot_lag_s: 0.1,
            robot_vx_max_m_per_s: f64::from(VX_MAX_M_PER_S),
            robot_vx_back_max_m_per_s: -f64::from(VX_MIN_M_PER_S),
            robot_vy_max_m_per_s: f64::from(VY_MAX_M_PER_S),
            robot_yaw_rate_max_rad_per_s: f64::from(YAW_SPEED_MAX_RAD_PER_S),
            robot_accel_max_m_per_s2: 4.0,
            robot_yaw_accel_max_rad_per_s2: 12.0,
            sensor_hz: 10.0,
            sensor_dead_zone_n: 0.0,
            person_model: PersonModel::Arm,
            cup_yaw_stiffness_n_per_rad: DEFAULT_CUP_YAW_STIFFNESS_N_PER_RAD,
            sensor_noise_n: 0.0,
            sensor_latency_s: 0.0,
        }
    }

    /// Distance (m) from the robot's CoM to the person's end of the object.
    #[must_use]
    pub fn end_radius_m(&self) -> f64 {
        self.cup_offset_m + self.lever_m
    }

    /// Checks every rule; returns the first violation.
    ///
    /// # Errors
    /// The first key that breaks its rule.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        const FINITE: &str = "must be finite";
        const POSITIVE: &str = "must be finite and > 0";
        const NON_NEGATIVE: &str = "must be finite and ≥ 0";
        for (field, value) in [
            ("distance_m", self.distance_m),
            ("angle_deg", self.angle_deg),
        ] {
            if !value.is_finite() {
                return Err(ScenarioError {
                    field,
                    rule: FINITE,
                });
            }
        }
        let positive = [
            ("move_time_s", self.move_time_s),
            ("duration_s", self.duration_s),
            ("person_stiffness_n_per_m", self.person_stiffness_n_per_m),
            ("lever_m", self.lever_m),
            ("robot_vx_max_m_per_s", self.robot_vx_max_m_per_s),
            ("robot_vx_back_max_m_per_s", self.robot_vx_back_max_m_per_s),
            ("robot_vy_max_m_per_s", self.robot_vy_max_m_per_s),
            (
                "robot_yaw_rate_max_rad_per_s",
                self.robot_yaw_rate_max_rad_per_s,
            ),
            ("robot_accel_max_m_per_s2", self.robot_accel_max_m_per_s2),
            (
                "robot_yaw_accel_max_rad_per_s2",
                self.robot_yaw_accel_max_rad_per_s2,
            ),
            ("sensor_hz", self.sensor_hz),
            (
                "cup_yaw_stiffness_n_per_rad",
                self.cup_yaw_stiffness_n_per_rad,
            ),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ScenarioError {
                    field,
                    rule: POSITIVE,
                });
            }
        }
        let non_negative = [
            ("start_delay_s", self.start_delay_s),
            ("person_damping_ns_per_m", self.person_damping_ns_per_m),
            ("cup_offset_m", self.cup_offset_m),
            ("robot_lag_s", self.robot_lag_s),
            ("sensor_dead_zone_n", self.sensor_dead_zone_n),
            ("sensor_noise_n", self.sensor_noise_n),
            ("sensor_latency_s", self.sensor_latency_s),
        ];
        for (field, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ScenarioError {
                    field,
                    rule: NON_NEGATIVE,
                });
            }
        }
        if !(self.detach_force_n.is_finite() && self.detach_force_n < 0.0) {
            return Err(ScenarioError {
                field: "detach_force_n",
                rule: "must be finite and < 0",
            });
        }
        if self.person_model == PersonModel::DampedEnd && self.person_damping_ns_per_m <= 0.0 {
            return Err(ScenarioError {
                field: "person_damping_ns_per_m",
                rule: "must be > 0 with person_model \"damped_end\" (the damping sets the end's velocity)",
            });
        }
        #[allow(clippy::cast_precision_loss)] // 32
        let in_flight = super::sensor_channel::MAX_IN_FLIGHT as f64 - 1.0;
        if self.sensor_latency_s * self.sensor_hz >= in_flight {
            return Err(ScenarioError {
                field: "sensor_latency_s",
                rule: "with sensor_hz, sensor_latency_s·sensor_hz must be < 31 (samples in flight)",
            });
        }
        if self.duration_s > MAX_DURATION_S {
            return Err(ScenarioError {
                field: "duration_s",
                rule: "must be ≤ 3600 s",
            });
        }
        if self.sensor_hz > MAX_SENSOR_HZ {
            return Err(ScenarioError {
                field: "sensor_hz",
                rule: "must be ≤ 10000 Hz",
            });
        }
        Ok(())
    }

    /// The scenario with `patch` laid over it, not validated.
    #[must_use]
    pub fn patched(&self, patch: &ScenarioPatch) -> Self {
        let mut s = *self;
        macro_rules! lay {
            ($($f:ident),*) => { $( if let Some(v) = patch.$f { s.$f = v; } )* };
        }
        lay!(
            distance_m,
            angle_deg,
            move_time_s,
            start_delay_s,
            duration_s,
            person_stiffness_n_per_m,
            person_damping_ns_per_m,
            lever_m,
            cup_offset_m,
            cup_pitch_moment_nm,
            detach_force_n,
            robot_lag_s,
            robot_vx_max_m_per_s,
            robot_vx_back_max_m_per_s,
            robot_vy_max_m_per_s,
            robot_yaw_rate_max_rad_per_s,
            robot_accel_max_m_per_s2,
            robot_yaw_accel_max_rad_per_s2,
            sensor_hz,
            sensor_dead_zone_n,
            person_model,
            cup_yaw_stiffness_n_per_rad,
            sensor_noise_n,
            sensor_latency_s
        );
        s
    }

    /// Parses a scenario file: a flat JSON object with any subset of the
    /// keys, laid over `self` and validated.
    ///
    /// # Errors
    /// [`ScenarioParseError::Json`] for malformed JSON, an unknown key or a
    /// wrong type; [`ScenarioParseError::Invalid`] for a broken rule.
    pub fn patched_from_json(&self, json: &str) -> Result<Self, ScenarioParseError> {
        let patch: ScenarioPatch = serde_json::from_str(json).map_err(ScenarioParseError::Json)?;
        let next = self.patched(&patch);
        next.validate().map_err(ScenarioParseError::Invalid)?;
        Ok(next)
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Self::new(ScenarioKind::default())
    }
}

/// Longest run (s) a scenario may ask for: bounds memory of a recorded run.
pub const MAX_DURATION_S: f64 = 3600.0;

/// Fastest simulated sensor (Hz): anything above the loop's 500 Hz already
/// samples every tick; the bound keeps the sample index (n = t · rate) far
/// from overflow (`--sensor-hz 1e300` panicked in the sensor's schedule).
pub const MAX_SENSOR_HZ: f64 = 10_000.0;

/// A scenario file: every key optional, unknown keys refused (DESIGN §7).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioPatch {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub move_time_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_delay_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub person_stiffness_n_per_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub person_damping_ns_per_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lever_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cup_offset_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cup_pitch_moment_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detach_force_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_lag_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_vx_max_m_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_vx_back_max_m_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_vy_max_m_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_yaw_rate_max_rad_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_accel_max_m_per_s2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_yaw_accel_max_rad_per_s2: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_dead_zone_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub person_model: Option<PersonModel>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cup_yaw_stiffness_n_per_rad: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_noise_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensor_latency_s: Option<f64>,
}

#[cfg(test)]
#[path = "scenario_tests.rs"]
mod tests;
