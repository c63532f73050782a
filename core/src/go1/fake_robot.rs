//! `FakeGo1`: a pure model of the Go1 for a local stand-in peer.
//!
//! It tracks the commanded body velocity with a first-order lag, integrates
//! its pose in the world frame, and, like the real robot (DESIGN.md §5),
//! keeps the last command for a while and stands once commands stop. Its
//! accelerometer is noisy like a real IMU, so no two states it sends are
//! byte-identical (the link's freshness rule, [`super::Freshness`]).

use serde::{Deserialize, Serialize};

use super::high_cmd::{
    VX_MAX_M_PER_S, VX_MIN_M_PER_S, VY_MAX_M_PER_S, YAW_SPEED_MAX_RAD_PER_S, clamp_finite,
};
use super::{Gait, HIGH_LEVEL_FLAG, HighCmd, HighState, Mode};

/// Default velocity-tracking time constant, s.
const DEFAULT_TIME_CONSTANT_S: f64 = 0.1;
/// After this long without a command the robot stands, s.
const DEFAULT_SILENCE_TIMEOUT_S: f64 = 1.0;
/// Largest integration sub-step, s: keeps the pose accurate for any dt.
const MAX_SUBSTEP_S: f64 = 0.001;
/// Most sub-steps per `step`, bounding its cost after a long gap.
const MAX_SUBSTEPS: u32 = 10_000;
/// Standing body height the fake reports, m.
const STANDING_BODY_HEIGHT_M: f32 = 0.28;
/// Amplitude of the accelerometer's noise, m/s² (a Go1's IMU shows a few
/// hundredths at rest).
const ACCEL_NOISE_M_PER_S2: f64 = 0.02;

/// A simulated Go1 answering high-level commands. Time is passed in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FakeGo1 {
    /// Velocity-tracking time constant, s (≤ 0: tracks instantly).
    pub time_constant_s: f64,
    /// Silence after which the robot stands, s.
    pub silence_timeout_s: f64,
    /// The robot's current mode.
    mode: Mode,
    /// Target (vx m/s, vy m/s, yaw rate rad/s), body frame.
    target_velocity_body: [f64; 3],
    /// Actual (vx m/s, vy m/s, yaw rate rad/s), body frame.
    velocity_body: [f64; 3],
    /// Pose (x m, y m, yaw rad), world frame.
    pose_world: [f64; 3],
    /// `levelFlag` of the last command, echoed in the state.
    level_flag: u8,
    /// Time of the last command, s.
    last_cmd_s: Option<f64>,
    /// Time of the last `step`, s.
    last_step_s: Option<f64>,
    /// IMU readings taken (one per `step`): seeds the sensor noise.
    #[serde(default)]
    readings: u64,
}

impl Default for FakeGo1 {
    fn default() -> Self {
        Self::new(DEFAULT_TIME_CONSTANT_S)
    }
}

impl FakeGo1 {
    /// A standing robot at the world origin with the given lag, s.
    #[must_use]
    pub fn new(time_constant_s: f64) -> Self {
        Self {
            time_constant_s,
            silence_timeout_s: DEFAULT_SILENCE_TIMEOUT_S,
            mode: Mode::IDLE,
            target_velocity_body: [0.0; 3],
            velocity_body: [0.0; 3],
            pose_world: [0.0; 3],
            level_flag: HIGH_LEVEL_FLAG,
            last_cmd_s: None,
            last_step_s: None,
            readings: 0,
        }
    }

    /// Takes a command received at `now_s`. Walk (mode 2) sets the target
    /// velocity, clamped to the trot limits (non-finite: 0); every other
    /// mode targets zero velocity.
    pub fn on_cmd(&mut self, cmd: &HighCmd, now_s: f64) {
        self.last_cmd_s = Some(now_s);
        self.level_flag = cmd.level_flag;
        self.mode = cmd.mode;
        self.target_velocity_body = if cmd.mode == Mode::WALK {
            let [vx, vy] = cmd.velocity_m_per_s;
            let yaw_limit = YAW_SPEED_MAX_RAD_PER_S;
            [
                f64::from(clamp_finite(vx, VX_MIN_M_PER_S, VX_MAX_M_PER_S)),
                f64::from(clamp_finite(vy, -VY_MAX_M_PER_S, VY_MAX_M_PER_S)),
                f64::from(clamp_finite(cmd.yaw_speed_rad_per_s, -yaw_limit, yaw_limit)),
            ]
        } else {
            [0.0; 3]
        };
    }

    /// Advances the model to `now_s` and returns the state the robot would
    /// send. The first call only starts the clock; a `now_s` at or before
    /// the last step (or not finite) does not move the robot.
    pub fn step(&mut self, now_s: f64) -> HighState {
        match self.last_step_s {
            None if now_s.is_finite() => self.last_step_s = Some(now_s),
            None => {}
            Some(from_s) => {
                let dt_s = now_s - from_s;
                if dt_s.is_finite() && dt_s > 0.0 {
                    self.advance(from_s, dt_s);
                    self.last_step_s = Some(now_s);
                }
            }
        }
        self.check_silence(now_s);
        self.readings = self.readings.wrapping_add(1);
        self.state()
    }

    /// The robot's current mode.
    #[must_use]
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Actual body velocity (vx m/s, vy m/s, yaw rate rad/s), body frame.
    #[must_use]
    pub fn velocity_body(&self) -> [f64; 3] {
        self.velocity_body
    }

    /// Pose (x m, y m, yaw rad), world frame.
    #[must_use]
    pub fn pose_world(&self) -> [f64; 3] {
        self.pose_world
    }

    /// Stands (target 0, mode 0) once no command came for the timeout.
    fn check_silence(&mut self, now_s: f64) {
        let silent = self
            .last_cmd_s
            .is_none_or(|t_s| now_s - t_s > self.silence_timeout_s);
        if silent {
            self.mode = Mode::IDLE;
            self.target_velocity_body = [0.0; 3];
        }
    }

    /// Integrates `dt_s` from `from_s` in equal sub-steps of at most
    /// `MAX_SUBSTEP_S` (longer only after a gap of over 10 s).
    fn advance(&mut self, from_s: f64, dt_s: f64) {
        let count = ((dt_s / MAX_SUBSTEP_S).ceil().min(f64::from(MAX_SUBSTEPS)) as u32).max(1);
        let h_s = dt_s / f64::from(count);
        for i in 1..=count {
            self.substep(h_s, from_s + h_s * f64::from(i));
        }
    }

    /// One sub-step of `h_s` ending at `t_s`: the exact zero-order-hold
    /// solution of the first-order lag for the velocity, then the pose at
    /// the mid-step heading.
    fn substep(&mut self, h_s: f64, t_s: f64) {
        self.check_silence(t_s);
        let alpha = if self.time_constant_s > 0.0 {
            1.0 - (-h_s / self.time_constant_s).exp()
        } else {
            1.0
        };
        for (v, target) in self.velocity_body.iter_mut().zip(self.target_velocity_body) {
            *v += alpha * (target - *v);
        }
        let [vx, vy, wz] = self.velocity_body;
        let [x, y, yaw] = self.pose_world;
        let (sin, cos) = (yaw + 0.5 * wz * h_s).sin_cos();
        self.pose_world = [
            x + (vx * cos - vy * sin) * h_s,
            y + (vx * sin + vy * cos) * h_s,
            yaw + wz * h_s,
        ];
    }

    /// The HighState contents for the current model state (f64 model,
    /// narrowed to the f32 wire).
    fn state(&self) -> HighState {
        let [x, y, yaw] = self.pose_world;
        let [vx, vy, wz] = self.velocity_body;
        let mut state = HighState {
            level_flag: self.level_flag,
            mode: self.mode,
            gait: if self.mode == Mode::WALK {
                Gait::TROT
            } else {
                Gait::IDLE
            },
            position_m: [x as f32, y as f32, 0.0],
            body_height_m: STANDING_BODY_HEIGHT_M,
            velocity_m_per_s: [vx as f32, vy as f32, 0.0],
            yaw_speed_rad_per_s: wz as f32,
            ..HighState::default()
        };
        let half_yaw = 0.5 * yaw;
        state.imu.quaternion_wxyz = [half_yaw.cos() as f32, 0.0, 0.0, half_yaw.sin() as f32];
        // The IMU reports yaw wrapped to (−π, π]; the model's stays continuous.
        state.imu.rpy_rad = [0.0, 0.0, yaw.sin().atan2(yaw.cos()) as f32];
        state.imu.gyroscope_rad_per_s = [0.0, 0.0, wz as f32];
        let noise = accel_noise(self.readings);
        state.imu.accelerometer_m_per_s2 = [noise[0], noise[1], 9.81 + noise[2]].map(|a| a as f32);
        state.bms.soc_percent = 100;
        state
    }
}

/// Uniform noise in ±[`ACCEL_NOISE_M_PER_S2`] per axis for reading `n`
/// (splitmix64: deterministic, so runs repeat bit for bit).
fn accel_noise(n: u64) -> [f64; 3] {
    let mut x = n;
    std::array::from_fn(|_| {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // 53 bits of a uniform u64
        let unit = (z >> 11) as f64 / (1u64 << 53) as f64;
        (2.0 * unit - 1.0) * ACCEL_NOISE_M_PER_S2
    })
}

#[cfg(test)]
mod tests;
