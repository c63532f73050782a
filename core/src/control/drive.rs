//! Manual drive: the operator positions the robot between
//! trials while a deadman lease holds. The limits are the drive's own,
//! below the admittance limits: a speed cap per axis, and an acceleration
//! cap, so a key press is never a step in velocity. The lease is the
//! age of the newest valid drive message, measured by the control thread
//! on the tick clock; past `lease_ms` the supervisor ramps to idle.

use serde::{Deserialize, Serialize};

use crate::params::ParamError;

/// The drive's limits and its lease (`[drive]` of `tandem.toml`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DriveLimits {
    /// |v_x|, |v_y| (m/s): positioning speed.
    pub v_max_xy: f64,
    /// |ω| (rad/s).
    pub omega_max: f64,
    /// |dv/dt| on x and y (m/s²) while driving.
    pub accel_xy: f64,
    /// |dω/dt| (rad/s²) while driving.
    pub accel_yaw: f64,
    /// No valid message for this long ends the drive (ms).
    pub lease_ms: u64,
    /// No valid message for this long frees the drive's one connection
    /// for another console (ms): a console that holds the socket and
    /// sends nothing locks every other console out for no longer. Longer
    /// than the dashboard's own close after 3 s without a hold, so a
    /// console between two holds is never cut off.
    pub slot_idle_ms: u64,
}

impl Default for DriveLimits {
    /// 0.3 m/s and 0.6 rad/s, reached in 0.3 s; a 150 ms lease (three
    /// messages at 20 Hz).
    fn default() -> Self {
        Self {
            v_max_xy: 0.3,
            omega_max: 0.6,
            accel_xy: 1.0,
            accel_yaw: 2.0,
            lease_ms: 150,
            slot_idle_ms: 5000,
        }
    }
}

/// The envelope of each limit (validated like every parameter).
/// The speeds stay below the Go1's (1.0 m/s lateral, 3.52 rad/s, DESIGN
/// §5) and the admittance defaults; the accelerations below the stop
/// ramp's; the lease between one tick's worth of messages at 50 Hz and a
/// second.
pub const V_MAX_XY_RANGE: (f64, f64) = (0.01, 0.5);
/// See [`V_MAX_XY_RANGE`].
pub const OMEGA_MAX_RANGE: (f64, f64) = (0.01, 1.5);
/// See [`V_MAX_XY_RANGE`].
pub const ACCEL_XY_RANGE: (f64, f64) = (0.05, 2.0);
/// See [`V_MAX_XY_RANGE`].
pub const ACCEL_YAW_RANGE: (f64, f64) = (0.05, 7.0);
/// See [`V_MAX_XY_RANGE`].
pub const LEASE_MS_RANGE: (u64, u64) = (40, 1000);
/// The slot's idle limit: from one lease (it cannot end sooner than the
/// drive it holds) to a minute.
pub const SLOT_IDLE_MS_RANGE: (u64, u64) = (40, 60_000);

impl DriveLimits {
    /// Checks every limit against its envelope.
    ///
    /// # Errors
    /// The first limit out of its range, named `drive.<name>`.
    pub fn validate(&self) -> Result<(), ParamError> {
        let within = |field: &'static str, x: f64, (lo, hi): (f64, f64), rule: &'static str| {
            if x.is_finite() && (lo..=hi).contains(&x) {
                Ok(())
            } else {
                Err(ParamError { field, rule })
            }
        };
        within(
            "drive.v_max_xy",
            self.v_max_xy,
            V_MAX_XY_RANGE,
            "must be within 0.01..=0.5 m/s",
        )?;
        within(
            "drive.omega_max",
            self.omega_max,
            OMEGA_MAX_RANGE,
            "must be within 0.01..=1.5 rad/s",
        )?;
        within(
            "drive.accel_xy",
            self.accel_xy,
            ACCEL_XY_RANGE,
            "must be within 0.05..=2.0 m/s²",
        )?;
        within(
            "drive.accel_yaw",
            self.accel_yaw,
            ACCEL_YAW_RANGE,
            "must be within 0.05..=7.0 rad/s²",
        )?;
        if !(LEASE_MS_RANGE.0..=LEASE_MS_RANGE.1).contains(&self.lease_ms) {
            return Err(ParamError {
                field: "drive.lease_ms",
                rule: "must be within 40..=1000 ms",
            });
        }
        if !(SLOT_IDLE_MS_RANGE.0..=SLOT_IDLE_MS_RANGE.1).contains(&self.slot_idle_ms)
            || self.slot_idle_ms < self.lease_ms
        {
            return Err(ParamError {
                field: "drive.slot_idle_ms",
                rule: "must be within 40..=60000 ms and at least drive.lease_ms",
            });
        }
        Ok(())
    }

    /// These limits with the speed caps lowered to the admittance limits
    /// `params` puts in force, where those are lower: a drive configured
    /// faster than the controller may go is held to the controller's caps.
    #[must_use]
    pub fn capped_by(&self, params: &crate::params::Params) -> Self {
        Self {
            v_max_xy: self.v_max_xy.min(params.v_max_xy),
            omega_max: self.omega_max.min(params.omega_max),
            ..*self
        }
    }

    /// The lease (s).
    #[must_use]
    pub fn lease_s(&self) -> f64 {
        self.lease_ms as f64 * 1e-3
    }

    /// Whether a target is one the drive takes: every axis finite and
    /// within its speed limit. Anything else is refused whole.
    #[must_use]
    pub fn admits(&self, v: &[f64; 3]) -> bool {
        let caps = [self.v_max_xy, self.v_max_xy, self.omega_max];
        v.iter()
            .zip(caps)
            .all(|(x, cap)| x.is_finite() && x.abs() <= cap)
    }

    /// The velocity `dt_s` later, moving from `v` toward `target` (clamped
    /// to the speed caps) by at most the acceleration caps on each axis.
    /// A `v` above a cap (one just lowered mid-drive) is clamped to it at
    /// once, not ramped down: a lowered limit is a limit from its first
    /// tick.
    /// A non-finite `v` starts from zero; a non-finite target is zero.
    #[must_use]
    pub fn step(&self, v: [f64; 3], target: [f64; 3], dt_s: f64) -> [f64; 3] {
        let caps = [self.v_max_xy, self.v_max_xy, self.omega_max];
        let accel = [self.accel_xy, self.accel_xy, self.accel_yaw];
        let dt_s = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        std::array::from_fn(|j| {
            let from = if v[j].is_finite() {
                v[j].clamp(-caps[j], caps[j])
            } else {
                0.0
            };
            let to = if target[j].is_finite() {
                target[j].clamp(-caps[j], caps[j])
            } else {
                0.0
            };
            let dv = accel[j] * dt_s;
            from + (to - from).clamp(-dv, dv)
        })
    }
}

/// The operator's newest valid drive message as the control thread hands
/// it to a tick: its target and how old it is on the tick clock.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveIntent {
    /// [v_x, v_y, ω] asked for (m/s, m/s, rad/s) in {B}.
    pub v: [f64; 3],
    /// Seconds since it arrived, at this tick.
    pub age_s: f64,
}

impl DriveIntent {
    /// Whether it still holds the lease under `limits`.
    #[must_use]
    pub fn holds(&self, limits: &DriveLimits) -> bool {
        self.age_s.is_finite()
            && self.age_s >= 0.0
            && self.age_s <= limits.lease_s()
            && limits.admits(&self.v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_valid_and_each_limit_has_an_envelope() {
        let d = DriveLimits::default();
        d.validate().expect("defaults");
        let bad = [
            (DriveLimits { v_max_xy: 0.6, ..d }, "drive.v_max_xy"),
            (
                DriveLimits {
                    v_max_xy: f64::NAN,
                    ..d
                },
                "drive.v_max_xy",
            ),
            (
                DriveLimits {
                    omega_max: 0.0,
                    ..d
                },
                "drive.omega_max",
            ),
            (DriveLimits { accel_xy: 5.0, ..d }, "drive.accel_xy"),
            (
                DriveLimits {
                    accel_yaw: f64::INFINITY,
                    ..d
                },
                "drive.accel_yaw",
            ),
            (DriveLimits { lease_ms: 10, ..d }, "drive.lease_ms"),
            (
                DriveLimits {
                    slot_idle_ms: 100,
                    ..d
                },
                "drive.slot_idle_ms",
            ),
            (
                DriveLimits {
                    slot_idle_ms: 120_000,
                    ..d
                },
                "drive.slot_idle_ms",
            ),
            (
                DriveLimits {
                    lease_ms: 5000,
                    ..d
                },
                "drive.lease_ms",
            ),
        ];
        for (limits, field) in bad {
            assert_eq!(limits.validate().expect_err(field).field, field);
        }
    }

    #[test]
    fn a_key_press_is_a_ramp_not_a_step_and_never_past_the_cap() {
        let d = DriveLimits::default();
        let mut v = [0.0; 3];
        let mut ticks = 0;
        // Full forward and full turn at once, asked far past the caps.
        while v != [d.v_max_xy, 0.0, d.omega_max] {
            let next = d.step(v, [5.0, 0.0, 9.0], 0.002);
            for j in 0..3 {
                let limit = if j == 2 { d.accel_yaw } else { d.accel_xy } * 0.002;
                assert!(
                    (next[j] - v[j]).abs() <= limit + 1e-12,
                    "axis {j}: {v:?} → {next:?}"
                );
            }
            assert!(next[0] <= d.v_max_xy && next[2] <= d.omega_max);
            v = next;
            ticks += 1;
            assert!(ticks < 1000, "{v:?}");
        }
        // 0.3 m/s at 1 m/s² is 0.3 s = 150 ticks; 0.6 rad/s at 2 rad/s² too.
        assert!((149..=151).contains(&ticks), "{ticks}");
        // Release: back toward zero at the same bound.
        let back = d.step(v, [0.0; 3], 0.002);
        assert!((back[0] - (d.v_max_xy - 0.002)).abs() < 1e-12, "{back:?}");
        assert_eq!(d.step([f64::NAN; 3], [f64::NAN; 3], 0.002), [0.0; 3]);
        assert_eq!(d.step(v, [0.0; 3], f64::NAN), v);
    }

    #[test]
    fn lower_admittance_limits_cap_the_drive() {
        let d = DriveLimits::default();
        let params = crate::params::Params {
            v_max_xy: 0.2,
            omega_max: 1.0,
            ..crate::params::Params::default()
        };
        let c = d.capped_by(&params);
        assert_eq!((c.v_max_xy, c.omega_max), (0.2, d.omega_max));
        assert_eq!(c.lease_ms, d.lease_ms);
        let mut v = [0.0; 3];
        for _ in 0..1000 {
            v = c.step(v, [0.3, 0.0, 0.6], 0.002);
        }
        assert_eq!(v, [0.2, 0.0, 0.6]);
    }

    #[test]
    fn the_lease_holds_for_lease_ms_and_a_bad_target_never_holds() {
        let d = DriveLimits::default();
        let fresh = DriveIntent {
            v: [0.1, 0.0, 0.0],
            age_s: 0.0,
        };
        assert!(fresh.holds(&d));
        assert!(
            DriveIntent {
                age_s: 0.150,
                ..fresh
            }
            .holds(&d)
        );
        assert!(
            !DriveIntent {
                age_s: 0.151,
                ..fresh
            }
            .holds(&d)
        );
        assert!(
            !DriveIntent {
                age_s: f64::NAN,
                ..fresh
            }
            .holds(&d)
        );
        assert!(
            !DriveIntent {
                age_s: -1.0,
                ..fresh
            }
            .holds(&d)
        );
        for v in [
            [f64::NAN, 0.0, 0.0],
            [1e9, 0.0, 0.0],
            [0.0, 0.0, 0.61],
            [0.0, -0.31, 0.0],
        ] {
            assert!(!d.admits(&v), "{v:?}");
            assert!(!DriveIntent { v, age_s: 0.0 }.holds(&d), "{v:?}");
        }
        assert!(d.admits(&[-0.3, 0.3, -0.6]));
    }
}
