//! The rules of DESIGN §6 and §8 over a whole parameter set: each numeric
//! parameter's own (its row of [`NUMERIC_PARAMS`]), then the rules that
//! join several; and the patches that either apply whole or not at all.

use thiserror::Error;

use super::{NUMERIC_PARAMS, Params, ParamsPatch};

/// The longest coast time M/(ζ_low·D) (s) allowed on any axis: with the
/// paper's values it is 6.5 s (x, y) and 3 s (yaw); beyond a minute the
/// robot walks on by itself long after the person let go.
pub const MAX_COAST_TIME_S: f64 = 60.0;

const COAST_RULE_XY: &str = "with zeta_low and damping_xy, the coast time mass_xy/(zeta_low·damping_xy) must be at most 60 s (how long the robot keeps walking once the person lets go)";
const COAST_RULE_THETA: &str = "with zeta_low and damping_theta, the coast time inertia_theta/(zeta_low·damping_theta) must be at most 60 s (how long the robot keeps turning once the person lets go)";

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
