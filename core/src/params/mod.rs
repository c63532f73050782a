//! Controller parameters: the names of DESIGN.md §6, the paper's §V defaults
//! (DESIGN §3), validation that names the field and the rule, and partial
//! updates ("patches") that either apply whole or not at all.

mod bap_mode;
mod numeric;

use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use bap_mode::BapMode;
pub use numeric::{FINITE_RULE, NUMERIC_PARAMS, NumericParam, Sign, numeric_param};

/// The longest coast time M/(ζ_low·D) (s) allowed on any axis: with the
/// paper's values it is 6.5 s (x, y) and 3 s (yaw); beyond a minute the
/// robot walks on by itself long after the person let go.
pub const MAX_COAST_TIME_S: f64 = 60.0;

const COAST_RULE_XY: &str = "with zeta_low and damping_xy, the coast time mass_xy/(zeta_low·damping_xy) must be at most 60 s (how long the robot keeps walking once the person lets go)";
const COAST_RULE_THETA: &str = "with zeta_low and damping_theta, the coast time inertia_theta/(zeta_low·damping_theta) must be at most 60 s (how long the robot keeps turning once the person lets go)";

/// How the damping factor ζ is chosen each tick (DESIGN §3 step 2).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum DampingMode {
    /// The paper's power-based law, eq. (damping_factor).
    #[default]
    Variable,
    /// ζ fixed at `zeta_low`.
    Low,
    /// ζ fixed at `zeta_high`.
    High,
}

impl DampingMode {
    /// The wire name ("variable" | "low" | "high").
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Variable => "variable",
            Self::Low => "low",
            Self::High => "high",
        }
    }
}

impl std::str::FromStr for DampingMode {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "variable" => Ok(Self::Variable),
            "low" => Ok(Self::Low),
            "high" => Ok(Self::High),
            _ => Err(ParamError {
                field: "damping_mode",
                rule: "must be one of \"variable\", \"low\", \"high\"",
            }),
        }
    }
}

/// A parameter that broke its rule. Both parts are fixed strings so the error
/// can be built on the control path without allocating.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("invalid parameter `{field}`: {rule}")]
pub struct ParamError {
    /// The DESIGN §6 name of the offending parameter.
    pub field: &'static str,
    /// The rule it broke, in words.
    pub rule: &'static str,
}

/// Every controller parameter, in SI units (DESIGN §3, §6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Params {
    /// Target translational inertia M_d (kg), the same on x and y.
    pub mass_xy: f64,
    /// Target rotational inertia m_θ (kg·m²).
    pub inertia_theta: f64,
    /// Base translational damping D_1 (N·s/m), the same on x and y.
    pub damping_xy: f64,
    /// Base rotational damping d_θ (N·m·s/rad).
    pub damping_theta: f64,
    /// Minimum damping factor ζ_low.
    pub zeta_low: f64,
    /// Maximum damping factor ζ_high.
    pub zeta_high: f64,
    /// Rate λ (1/W) of the exponential in ζ(P⁺).
    pub lambda: f64,
    /// Barrier gain k1 of the non-linear term.
    pub k1: f64,
    /// Barrier gain k2 of the linear term.
    pub k2: f64,
    /// Region of effect f0 (N) of the barrier potential.
    pub f0: f64,
    /// Chamber distance β (m) from the cup centre along y of {B}.
    pub beta: f64,
    /// Stiffness κ of the cup's deformable part (N/m as in the paper).
    pub kappa: f64,
    /// Chamber force (N) below which the object detaches; negative.
    pub f_min: f64,
    /// Clamp (N·m) on the BAP torque F_v,z.
    pub tau_v_max: f64,
    /// Limit (m/s) on each of v_x, v_y.
    pub v_max_xy: f64,
    /// Limit (rad/s) on the yaw rate.
    pub omega_max: f64,
    /// Whether the barrier torque is applied.
    pub bap: bool,
    /// How ζ is chosen.
    pub damping_mode: DampingMode,
    /// Which forces the barrier sees: the held sample (`paper`) or the
    /// predicted f̂ (`predictive`).
    pub bap_mode: BapMode,
    /// ŝ (N/rad): the predictive BAP's chamber sensitivity to heading error.
    pub s_hat: f64,
    /// b̂ (N·s/rad): the predictive BAP's chamber sensitivity to yaw-rate error.
    pub b_hat: f64,
    /// τ̂ (s): the predictive BAP's model of the robot's velocity lag.
    pub tau_hat: f64,
}

impl Default for Params {
    /// The paper's §V values (DESIGN §3).
    fn default() -> Self {
        Self {
            mass_xy: 13.0,
            inertia_theta: 1.5,
            damping_xy: 20.0,
            damping_theta: 5.0,
            zeta_low: 0.1,
            zeta_high: 1.0,
            lambda: 3.0,
            k1: 10.0,
            k2: 1.0,
            f0: 20.0,
            beta: 0.04,
            kappa: 20.0,
            f_min: -48.0,
            tau_v_max: 20.0,
            v_max_xy: 1.0,
            omega_max: 3.52,
            bap: true,
            damping_mode: DampingMode::Variable,
            bap_mode: BapMode::Paper,
            // The stiff cup (≈ 1.5 kN/rad), its yaw-rate term,
            // and the simulated Go1's 0.1 s lag (DESIGN §7). Calibrate them
            // (`tandem calibrate bap`) before trusting `predictive`.
            s_hat: 1500.0,
            b_hat: 100.0,
            tau_hat: 0.1,
        }
    }
}

/// Every parameter name of DESIGN §6, in its order (the JSON keys of
/// [`Params`]).
pub const PARAM_NAMES: [&str; 22] = [
    "mass_xy",
    "inertia_theta",
    "damping_xy",
    "damping_theta",
    "zeta_low",
    "zeta_high",
    "lambda",
    "k1",
    "k2",
    "f0",
    "beta",
    "kappa",
    "f_min",
    "tau_v_max",
    "v_max_xy",
    "omega_max",
    "bap",
    "damping_mode",
    "bap_mode",
    "s_hat",
    "b_hat",
    "tau_hat",
];

impl Params {
    /// Checks every rule of DESIGN §6 and §8: each numeric parameter's own
    /// rules in table order ([`NUMERIC_PARAMS`]: finite, its sign, then its
    /// envelope), then the combined rules: zeta_low ≤ zeta_high, and on each
    /// axis a coast time M/(ζ_low·D) of at most [`MAX_COAST_TIME_S`].
    /// Returns the first violation.
    ///
    /// # Errors
    /// The first field that breaks its rule.
    pub fn validate(&self) -> Result<(), ParamError> {
        for f in NUMERIC_PARAMS {
            f.check(f.get(self)).map_err(|rule| ParamError {
                field: f.name,
                rule,
            })?;
        }
        if self.zeta_low > self.zeta_high {
            return Err(ParamError {
                field: "zeta_low",
                rule: "must be ≤ zeta_high",
            });
        }
        // How long the admittance takes to lose 63 % of its speed once the
        // person lets go, at the lowest damping: the low mode holds ζ_low
        // for ever (the variable mode returns to ζ_high at zero power).
        if self.mass_xy / (self.zeta_low * self.damping_xy) > MAX_COAST_TIME_S {
            return Err(ParamError {
                field: "mass_xy",
                rule: COAST_RULE_XY,
            });
        }
        if self.inertia_theta / (self.zeta_low * self.damping_theta) > MAX_COAST_TIME_S {
            return Err(ParamError {
                field: "inertia_theta",
                rule: COAST_RULE_THETA,
            });
        }
        Ok(())
    }

    /// Target inertia per axis `[M_d, M_d, m_θ]` (DESIGN §3 step 5).
    #[must_use]
    pub fn inertia(&self) -> [f64; 3] {
        [self.mass_xy, self.mass_xy, self.inertia_theta]
    }

    /// Base damping per axis `[D_1, D_1, d_θ]` (DESIGN §3 step 5).
    #[must_use]
    pub fn damping(&self) -> [f64; 3] {
        [self.damping_xy, self.damping_xy, self.damping_theta]
    }

    /// Velocity limits per axis `[v_max, v_max, ω_max]`.
    #[must_use]
    pub fn velocity_limits(&self) -> [f64; 3] {
        [self.v_max_xy, self.v_max_xy, self.omega_max]
    }

    /// Applies a patch, validating the result as a whole: on error `self`
    /// is untouched.
    ///
    /// # Errors
    /// The first rule the patched parameters break.
    pub fn apply(&mut self, patch: &ParamsPatch) -> Result<(), ParamError> {
        let next = self.patched(patch);
        next.validate()?;
        *self = next;
        Ok(())
    }

    /// The parameters with `patch` laid over them, not validated.
    #[must_use]
    pub fn patched(&self, patch: &ParamsPatch) -> Self {
        let mut p = *self;
        for f in NUMERIC_PARAMS {
            if let Some(v) = f.in_patch(patch) {
                f.set(&mut p, v);
            }
        }
        if let Some(bap) = patch.bap {
            p.bap = bap;
        }
        if let Some(mode) = patch.damping_mode {
            p.damping_mode = mode;
        }
        if let Some(mode) = patch.bap_mode {
            p.bap_mode = mode;
        }
        p
    }

    /// Parses a parameter file or request body: a JSON object holding any
    /// subset of the names, laid over `self` and validated.
    ///
    /// # Errors
    /// [`ParamsParseError::Json`] for malformed JSON, an unknown field or a
    /// wrong type; [`ParamsParseError::Invalid`] for a broken rule.
    pub fn patched_from_json(&self, json: &str) -> Result<Self, ParamsParseError> {
        let patch: ParamsPatch = serde_json::from_str(json).map_err(ParamsParseError::Json)?;
        let next = self.patched(&patch);
        next.validate().map_err(ParamsParseError::Invalid)?;
        Ok(next)
    }
}

/// Why a parameter document was refused.
#[derive(Debug, Error)]
pub enum ParamsParseError {
    /// Not JSON, an unknown field, or a value of the wrong type.
    #[error("malformed parameters: {0}")]
    Json(#[source] serde_json::Error),
    /// Well-formed, but a value breaks its rule.
    #[error(transparent)]
    Invalid(ParamError),
}

/// A partial update: every field optional, unknown fields refused. Used by
/// parameter files, `PATCH /api/params`, `tandem.toml`'s `[params]` and
/// experiment runs.
///
/// A numeric field given as `null` is not "absent": it reads as NaN, so
/// validation refuses it naming the field ([`FINITE_RULE`], a 422 from the
/// server). A browser's `JSON.stringify(NaN)` is `null`, and serde_json
/// writes a NaN as `null` too, so both directions agree. Only a key left
/// out is `None`.
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParamsPatch {
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub mass_xy: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub inertia_theta: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub damping_xy: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub damping_theta: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub zeta_low: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub zeta_high: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub lambda: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub k1: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub k2: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub f0: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub beta: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub kappa: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub f_min: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub tau_v_max: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub v_max_xy: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub omega_max: Option<f64>,
    #[serde(
        default,
        deserialize_with = "bap_not_null",
        skip_serializing_if = "Option::is_none"
    )]
    pub bap: Option<bool>,
    #[serde(
        default,
        deserialize_with = "damping_mode_not_null",
        skip_serializing_if = "Option::is_none"
    )]
    pub damping_mode: Option<DampingMode>,
    #[serde(
        default,
        deserialize_with = "bap_mode::bap_mode_not_null",
        skip_serializing_if = "Option::is_none"
    )]
    pub bap_mode: Option<BapMode>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub s_hat: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub b_hat: Option<f64>,
    #[serde(
        default,
        deserialize_with = "null_is_nan",
        skip_serializing_if = "Option::is_none"
    )]
    pub tau_hat: Option<f64>,
}

/// `deserialize_with` for the numeric fields of [`ParamsPatch`]: a number
/// is `Some(number)` and `null` is `Some(NaN)` (refused by validation,
/// naming the field); a missing key never gets here (`default`: `None`).
fn null_is_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
    Ok(Some(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN)))
}

/// `deserialize_with` for [`ParamsPatch::bap`]: `null` is an error naming
/// the field (there is no invalid boolean for validation to refuse).
fn bap_not_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<bool>, D::Error> {
    Option::<bool>::deserialize(d)?.map(Some).ok_or_else(|| {
        serde::de::Error::custom(
            "`bap`: null is not a boolean (send true or false, or leave the key out)",
        )
    })
}

/// `deserialize_with` for [`ParamsPatch::damping_mode`]: `null` is an error
/// naming the field.
fn damping_mode_not_null<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<DampingMode>, D::Error> {
    Option::<DampingMode>::deserialize(d)?.map(Some).ok_or_else(|| {
        serde::de::Error::custom(
            "`damping_mode`: null is not one of \"variable\", \"low\", \"high\" (leave the key out to keep it)",
        )
    })
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod envelope_tests;
