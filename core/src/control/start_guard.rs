//! The start guard: the admittance law is not started into a preload.
//!
//! Started while the person already pulls, the law's first ticks answer
//! the whole standing force at once: from rest, ζ = ζ_high (P = 0) and the
//! state accelerates at u/M (DESIGN §3), a 150 N preload to v_max in under
//! 0.1 s, after which the variable damping swings it back. A person pulls
//! while the robot stands whenever they take up the load before the
//! operator presses Start. So a start is refused while the measured
//! wrench exceeds what a start may answer, and the loop decides it on its
//! own tick, with the wrench it holds (no race with the API).
//!
//! The defaults hold a start to the manual drive's own acceleration caps
//! (`[drive] accel_xy` 1 m/s², `accel_yaw` 2 rad/s²) at the paper's
//! inertia (M_d = 13 kg, m_θ = 1.5 kg·m², DESIGN §3): a start is then no
//! harsher than a key press. 13 N is also well under the barrier's margin
//! f0 = 20 N and its steady speed F/(ζ_high·D) = 0.65 m/s under v_max.

use serde::{Deserialize, Serialize};

use crate::params::ParamError;

/// The largest wrench a start may begin under.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StartGuard {
    /// |(f_x, f_y)| of u_h at most (N).
    pub max_force_n: f64,
    /// |τ_z| of u_h at most (N·m).
    pub max_torque_nm: f64,
}

impl Default for StartGuard {
    /// 13 N (M_d · 1 m/s²) and 3 N·m (m_θ · 2 rad/s²).
    fn default() -> Self {
        Self {
            max_force_n: 13.0,
            max_torque_nm: 3.0,
        }
    }
}

/// The envelope of `max_force_n`: a guard below the sensor's own noise
/// would refuse every start; above 200 N it guards nothing a person can
/// pull.
pub const MAX_FORCE_RANGE: (f64, f64) = (1.0, 200.0);
/// The envelope of `max_torque_nm`, likewise.
pub const MAX_TORQUE_RANGE: (f64, f64) = (0.1, 30.0);

impl StartGuard {
    /// Whether a start may begin under `u_h` = [f_x, f_y, τ_z]: finite and
    /// within both bounds.
    #[must_use]
    pub fn admits(&self, u_h: [f64; 3]) -> bool {
        let force = u_h[0].hypot(u_h[1]);
        force.is_finite()
            && u_h[2].is_finite()
            && force <= self.max_force_n
            && u_h[2].abs() <= self.max_torque_nm
    }

    /// Checks both bounds against their envelopes.
    ///
    /// # Errors
    /// The first bound out of range, named as `tandem.toml` names it.
    pub fn validate(&self) -> Result<(), ParamError> {
        let within = |x: f64, (lo, hi): (f64, f64)| x.is_finite() && (lo..=hi).contains(&x);
        if !within(self.max_force_n, MAX_FORCE_RANGE) {
            return Err(ParamError {
                field: "control.start_max_force_n",
                rule: "must be within 1..=200 N",
            });
        }
        if !within(self.max_torque_nm, MAX_TORQUE_RANGE) {
            return Err(ParamError {
                field: "control.start_max_torque_nm",
                rule: "must be within 0.1..=30 N·m",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preload_past_either_bound_or_no_number_is_refused() {
        let g = StartGuard::default();
        assert!(g.admits([0.0; 3]));
        assert!(g.admits([9.0, -9.0, 2.9]), "|(9, −9)| = 12.7 N");
        assert!(!g.admits([10.0, -10.0, 0.0]), "|(10, −10)| = 14.1 N");
        assert!(!g.admits([150.0, 0.0, 0.0]));
        assert!(!g.admits([0.0, 0.0, -3.5]));
        assert!(!g.admits([f64::NAN, 0.0, 0.0]));
        assert!(!g.admits([0.0, 0.0, f64::INFINITY]));
    }

    #[test]
    fn the_bounds_have_envelopes() {
        assert_eq!(StartGuard::default().validate(), Ok(()));
        for (g, field) in [
            (
                StartGuard {
                    max_force_n: 0.5,
                    ..StartGuard::default()
                },
                "control.start_max_force_n",
            ),
            (
                StartGuard {
                    max_torque_nm: f64::NAN,
                    ..StartGuard::default()
                },
                "control.start_max_torque_nm",
            ),
        ] {
            assert_eq!(g.validate().map_err(|e| e.field), Err(field));
        }
    }
}
