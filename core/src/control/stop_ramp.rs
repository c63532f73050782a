//! The stop ramp: each axis moves towards zero at a bounded deceleration,
//! so a stop never jerks the robot (or the person holding the object).

use serde::{Deserialize, Serialize};

/// Deceleration limits of a commanded stop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct StopRamp {
    /// |dv/dt| on x and y (m/s²).
    pub decel_xy_m_per_s2: f64,
    /// |dω/dt| (rad/s²).
    pub decel_yaw_rad_per_s2: f64,
}

impl Default for StopRamp {
    /// From full speed (1 m/s, 3.52 rad/s) to rest in 0.5 s.
    fn default() -> Self {
        Self {
            decel_xy_m_per_s2: 2.0,
            decel_yaw_rad_per_s2: 7.04,
        }
    }
}

impl StopRamp {
    /// The velocity `dt_s` later: each axis `dt · decel` closer to zero,
    /// never past it. A non-finite velocity goes straight to zero.
    #[must_use]
    pub fn step(&self, v: [f64; 3], dt_s: f64) -> [f64; 3] {
        let limits = [
            self.decel_xy_m_per_s2,
            self.decel_xy_m_per_s2,
            self.decel_yaw_rad_per_s2,
        ];
        let dt_s = if dt_s.is_finite() { dt_s.max(0.0) } else { 0.0 };
        std::array::from_fn(|j| {
            let vj = v[j];
            if !vj.is_finite() {
                return 0.0;
            }
            let dv = limits[j] * dt_s;
            if vj.abs() <= dv {
                0.0
            } else {
                vj - dv.copysign(vj)
            }
        })
    }

    /// Whether every axis is at rest.
    #[must_use]
    pub fn at_rest(v: &[f64; 3]) -> bool {
        v.iter().all(|x| *x == 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_down_without_overshoot() {
        let ramp = StopRamp::default();
        let mut v = [1.0, -0.5, 3.52];
        let mut ticks = 0;
        while !StopRamp::at_rest(&v) {
            let next = ramp.step(v, 0.002);
            for j in 0..3 {
                assert!(next[j].abs() <= v[j].abs(), "monotone");
                assert!(next[j] * v[j] >= 0.0, "never past zero");
            }
            v = next;
            ticks += 1;
            assert!(ticks < 1000);
        }
        assert!(
            (250..=251).contains(&ticks),
            "1 m/s at 2 m/s² is 0.5 s (± rounding): {ticks}"
        );
        assert_eq!(ramp.step([f64::NAN, 0.1, 0.0], 0.002)[0], 0.0);
        assert_eq!(ramp.step([0.3, 0.0, 0.0], f64::NAN), [0.3, 0.0, 0.0]);
    }
}
