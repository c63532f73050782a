//! The simulated Go1 (DESIGN §7): the gait tracks the commanded body
//! velocity with a first-order lag, limited in velocity and acceleration,
//! and the pose integrates in the world frame.

use serde::{Deserialize, Serialize};

use super::scenario::Scenario;

/// The robot's limits and lag, taken from a [`Scenario`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RobotModel {
    /// Tracking time constant τ (s); 0 tracks the (limited) command at once.
    pub lag_s: f64,
    /// Largest forward v_x (m/s).
    pub vx_max_m_per_s: f64,
    /// Largest backward speed (m/s, positive).
    pub vx_back_max_m_per_s: f64,
    /// Largest |v_y| (m/s).
    pub vy_max_m_per_s: f64,
    /// Largest |ω| (rad/s).
    pub yaw_rate_max_rad_per_s: f64,
    /// Largest |dv_x/dt|, |dv_y/dt| (m/s²).
    pub accel_max_m_per_s2: f64,
    /// Largest |dω/dt| (rad/s²).
    pub yaw_accel_max_rad_per_s2: f64,
}

impl RobotModel {
    /// The robot of `scenario`.
    #[must_use]
    pub fn from_scenario(s: &Scenario) -> Self {
        Self {
            lag_s: s.robot_lag_s,
            vx_max_m_per_s: s.robot_vx_max_m_per_s,
            vx_back_max_m_per_s: s.robot_vx_back_max_m_per_s,
            vy_max_m_per_s: s.robot_vy_max_m_per_s,
            yaw_rate_max_rad_per_s: s.robot_yaw_rate_max_rad_per_s,
            accel_max_m_per_s2: s.robot_accel_max_m_per_s2,
            yaw_accel_max_rad_per_s2: s.robot_yaw_accel_max_rad_per_s2,
        }
    }

    /// The command clamped to the gait's velocity limits (non-finite: 0).
    #[must_use]
    pub fn limit_command(&self, command_v: [f64; 3]) -> [f64; 3] {
        let lo = [
            -self.vx_back_max_m_per_s,
            -self.vy_max_m_per_s,
            -self.yaw_rate_max_rad_per_s,
        ];
        let hi = [
            self.vx_max_m_per_s,
            self.vy_max_m_per_s,
            self.yaw_rate_max_rad_per_s,
        ];
        std::array::from_fn(|j| {
            let c = command_v[j];
            if c.is_finite() {
                c.clamp(lo[j], hi[j])
            } else {
                0.0
            }
        })
    }
}

/// The robot's physical state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotState {
    /// Pose [x (m), y (m), θ (rad)] in the world frame (the start frame).
    pub pose_world: [f64; 3],
    /// Actual body velocity [v_x (m/s), v_y (m/s), ω (rad/s)] in {B}.
    pub velocity_body: [f64; 3],
}

impl RobotState {
    /// Advances `dt_s` under `command_v` (body frame): the exact step of the
    /// first-order lag τ v̇ = v_c − v towards the limited command, the change
    /// clamped to the acceleration limits, then the pose at the mid-step
    /// heading with the mean of the old and new velocity.
    pub fn step(&mut self, model: &RobotModel, command_v: [f64; 3], dt_s: f64) {
        let target = model.limit_command(command_v);
        let alpha = if model.lag_s > 0.0 {
            1.0 - (-dt_s / model.lag_s).exp()
        } else {
            1.0
        };
        let accel = [
            model.accel_max_m_per_s2,
            model.accel_max_m_per_s2,
            model.yaw_accel_max_rad_per_s2,
        ];
        let old = self.velocity_body;
        for j in 0..3 {
            let max_change = accel[j] * dt_s;
            let change = (alpha * (target[j] - old[j])).clamp(-max_change, max_change);
            self.velocity_body[j] = old[j] + change;
        }
        let mean: [f64; 3] = std::array::from_fn(|j| 0.5 * (old[j] + self.velocity_body[j]));
        let [x, y, theta] = self.pose_world;
        let (sin, cos) = (theta + 0.5 * mean[2] * dt_s).sin_cos();
        self.pose_world = [
            x + (cos * mean[0] - sin * mean[1]) * dt_s,
            y + (sin * mean[0] + cos * mean[1]) * dt_s,
            theta + mean[2] * dt_s,
        ];
    }

    /// World position (m) and world velocity (m/s) of the body point at
    /// `body_x_m` on the robot's x axis (the cup, the object's end).
    #[must_use]
    pub fn point_on_x_axis(&self, body_x_m: f64) -> ([f64; 2], [f64; 2]) {
        let [x, y, theta] = self.pose_world;
        let [vx, vy, omega] = self.velocity_body;
        let (sin, cos) = theta.sin_cos();
        let position = [x + cos * body_x_m, y + sin * body_x_m];
        // Body-frame velocity of the point: v + ω ẑ × (body_x, 0).
        let (pvx, pvy) = (vx, vy + omega * body_x_m);
        let velocity = [cos * pvx - sin * pvy, sin * pvx + cos * pvy];
        (position, velocity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::Scenario;

    const DT: f64 = 0.002;

    fn model() -> RobotModel {
        RobotModel::from_scenario(&Scenario::default())
    }

    #[test]
    fn lag_reaches_63_percent_after_one_time_constant() {
        let m = RobotModel {
            accel_max_m_per_s2: 1e9,
            yaw_accel_max_rad_per_s2: 1e9,
            ..model()
        };
        let mut r = RobotState::default();
        for _ in 0..50 {
            r.step(&m, [0.5, 0.0, 1.0], DT);
        }
        // 50 × 2 ms = τ = 0.1 s: 1 − e⁻¹ of the way.
        let frac = 1.0 - (-1.0f64).exp();
        assert!((r.velocity_body[0] - 0.5 * frac).abs() < 1e-12);
        assert!((r.velocity_body[2] - frac).abs() < 1e-12);
    }

    #[test]
    fn limits_clamp_velocity_and_acceleration() {
        let m = model();
        let mut r = RobotState::default();
        r.step(&m, [10.0, -10.0, f64::NAN], DT);
        // Acceleration limit: 4 m/s² × 2 ms.
        assert!((r.velocity_body[0] - 0.008).abs() < 1e-15);
        assert!((r.velocity_body[1] + 0.008).abs() < 1e-15);
        assert_eq!(r.velocity_body[2], 0.0, "non-finite command is 0");
        for _ in 0..5000 {
            r.step(&m, [10.0, -10.0, -10.0], DT);
        }
        assert!((r.velocity_body[0] - 1.5).abs() < 1e-9);
        assert!((r.velocity_body[1] + 1.0).abs() < 1e-9);
        assert!((r.velocity_body[2] + 4.0).abs() < 1e-9);
        // The Go1's f32 trot limit, −1.1 m/s.
        assert!((m.limit_command([-5.0, 0.0, 0.0])[0] + 1.1).abs() < 1e-6);
    }

    #[test]
    fn turning_in_place_traces_a_circle_with_the_object_end() {
        let m = RobotModel {
            lag_s: 0.0,
            ..model()
        };
        let mut r = RobotState {
            velocity_body: [0.0, 0.0, 1.0],
            ..RobotState::default()
        };
        let steps = (std::f64::consts::FRAC_PI_2 / DT).round() as usize;
        for _ in 0..steps {
            r.step(&m, [0.0, 0.0, 1.0], DT);
        }
        let (p, v) = r.point_on_x_axis(0.93);
        assert!(p[0].abs() < 2e-3 && (p[1] - 0.93).abs() < 1e-5, "{p:?}");
        // Moving in −x at 0.93 m/s.
        assert!((v[0] + 0.93).abs() < 2e-3 && v[1].abs() < 2e-3, "{v:?}");
    }

    #[test]
    fn straight_line_in_the_heading() {
        let m = RobotModel {
            lag_s: 0.0,
            ..model()
        };
        let mut r = RobotState {
            pose_world: [1.0, 2.0, std::f64::consts::FRAC_PI_2],
            velocity_body: [0.5, 0.0, 0.0],
        };
        for _ in 0..500 {
            r.step(&m, [0.5, 0.0, 0.0], DT);
        }
        assert!((r.pose_world[0] - 1.0).abs() < 1e-12);
        assert!((r.pose_world[1] - 2.5).abs() < 1e-12);
    }
}
