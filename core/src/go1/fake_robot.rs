//! `FakeGo1`: a pure model of the Go1 for a local stand-in peer.
//!
//! It tracks the commanded body velocity with a first-order lag, integrates
//! its pose in the world frame, and, like the real robot (DESIGN.md §5),
//! keeps the last command for a while and stands once commands stop. In
//! force stand (mode 1) the body leans and rises to the commanded `euler`
//! and `bodyHeight` with the same lag. Joints, feet and battery read as a
//! standing Go1's ([`body`]), so an SDK program sees plausible numbers in
//! every field it is likely to print. Its accelerometer is noisy like a
//! real IMU, so no two states it sends are byte-identical (the link's
//! freshness rule, [`super::Freshness`]). Time is passed in; a step
//! allocates nothing.

use serde::{Deserialize, Serialize};

use super::high_cmd::{
    VX_MAX_M_PER_S, VX_MIN_M_PER_S, VY_MAX_M_PER_S, YAW_SPEED_MAX_RAD_PER_S, clamp_finite,
};
use super::{Gait, HIGH_LEVEL_FLAG, HighCmd, HighState, Mode};

mod body;

/// Default velocity-tracking time constant, s.
const DEFAULT_TIME_CONSTANT_S: f64 = 0.1;
/// After this long without a command the robot stands, s.
const DEFAULT_SILENCE_TIMEOUT_S: f64 = 1.0;
/// Largest integration sub-step, s: keeps the pose accurate for any dt.
const MAX_SUBSTEP_S: f64 = 0.001;
/// Most sub-steps per `step`, bounding its cost after a long gap.
const MAX_SUBSTEPS: u32 = 10_000;
/// Standing body height the fake reports, m (comm.h's HighState default).
const STANDING_BODY_HEIGHT_M: f64 = 0.28;
/// Foot raise height while walking, m (comm.h's HighState default).
const FOOT_RAISE_HEIGHT_M: f32 = 0.08;
/// Force-stand limits of comm.h (go1 3.8.x, HighCmd): roll, pitch, yaw of
/// the body, rad, each ±; a command beyond them is held at the limit.
const EULER_MAX_RAD: [f32; 3] = [0.75, 0.75, 0.6];
/// comm.h's `bodyHeight` delta range, m.
const BODY_HEIGHT_DELTA_M: (f32, f32) = (-0.13, 0.03);
/// comm.h's `footRaiseHeight` delta range, m.
const FOOT_RAISE_DELTA_M: (f32, f32) = (-0.06, 0.03);
/// IMU temperature, °C.
const IMU_TEMPERATURE_C: i8 = 34;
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
    /// The gait it walks in: the commanded one in walk, idle otherwise.
    #[serde(default)]
    gait: Gait,
    /// Foot raise height delta of the walk command, m.
    #[serde(default)]
    foot_raise_delta_m: f32,
    /// Target body pose (roll rad, pitch rad, yaw rad from the heading,
    /// height m from the standing height): the force-stand command's.
    #[serde(default)]
    target_pose_body: [f64; 4],
    /// Actual body pose, lagging the target like the velocity.
    #[serde(default)]
    pose_body: [f64; 4],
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
            gait: Gait::IDLE,
            foot_raise_delta_m: 0.0,
            target_pose_body: [0.0; 4],
            pose_body: [0.0; 4],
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
    /// velocity, clamped to its gait's limits (non-finite: 0), and reports
    /// that gait; force stand (mode 1) sets the target body pose from
    /// `euler` and `bodyHeight`, clamped to comm.h's ranges; every other
    /// mode targets zero velocity and the standing pose.
    pub fn on_cmd(&mut self, cmd: &HighCmd, now_s: f64) {
        self.last_cmd_s = Some(now_s);
        self.level_flag = cmd.level_flag;
        self.mode = cmd.mode;
        self.target_velocity_body = [0.0; 3];
        self.target_pose_body = [0.0; 4];
        self.gait = Gait::IDLE;
        self.foot_raise_delta_m = 0.0;
        if cmd.mode == Mode::WALK {
            self.gait = walking_gait(cmd.gait);
            let limits = GaitLimits::of(self.gait);
            let [vx, vy] = cmd.velocity_m_per_s;
            let yaw_limit = limits.yaw_speed_rad_per_s;
            self.target_velocity_body = [
                f64::from(clamp_finite(vx, limits.vx_m_per_s.0, limits.vx_m_per_s.1)),
                f64::from(clamp_finite(vy, -limits.vy_m_per_s, limits.vy_m_per_s)),
                f64::from(clamp_finite(cmd.yaw_speed_rad_per_s, -yaw_limit, yaw_limit)),
            ];
            let (low, high) = FOOT_RAISE_DELTA_M;
            self.foot_raise_delta_m = clamp_finite(cmd.foot_raise_height_m, low, high);
        } else if cmd.mode == Mode::FORCE_STAND {
            let [roll, pitch, yaw] = std::array::from_fn(|i| {
                clamp_finite(cmd.euler_rad[i], -EULER_MAX_RAD[i], EULER_MAX_RAD[i])
            });
            let (low, high) = BODY_HEIGHT_DELTA_M;
            let height = clamp_finite(cmd.body_height_m, low, high);
            self.target_pose_body = [roll, pitch, yaw, height].map(f64::from);
        }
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

    /// Body pose over the feet (roll rad, pitch rad, yaw rad from the
    /// heading, height m from the standing height): what force stand moves.
    #[must_use]
    pub fn pose_body(&self) -> [f64; 4] {
        self.pose_body
    }

    /// Stands (target 0, mode 0) once no command came for the timeout.
    fn check_silence(&mut self, now_s: f64) {
        let silent = self
            .last_cmd_s
            .is_none_or(|t_s| now_s - t_s > self.silence_timeout_s);
        if silent {
            self.mode = Mode::IDLE;
            self.gait = Gait::IDLE;
            self.target_velocity_body = [0.0; 3];
            self.target_pose_body = [0.0; 4];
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
    /// solution of the first-order lag for the velocity and the body pose,
    /// then the world pose at the mid-step heading.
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
        for (p, target) in self.pose_body.iter_mut().zip(self.target_pose_body) {
            *p += alpha * (target - *p);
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
        let [x, y, heading] = self.pose_world;
        let [vx, vy, wz] = self.velocity_body;
        let [roll, pitch, yaw_offset, height_delta] = self.pose_body;
        // How fast the body pose moves: the lag's own derivative.
        let rate = |i: usize| {
            if self.time_constant_s > 0.0 {
                (self.target_pose_body[i] - self.pose_body[i]) / self.time_constant_s
            } else {
                0.0
            }
        };
        let walking = self.mode == Mode::WALK;
        let body_height_m = STANDING_BODY_HEIGHT_M + height_delta;
        let mut state = HighState {
            level_flag: self.level_flag,
            mode: self.mode,
            gait: self.gait,
            foot_raise_height_m: FOOT_RAISE_HEIGHT_M + self.foot_raise_delta_m,
            position_m: [x as f32, y as f32, 0.0],
            body_height_m: body_height_m as f32,
            velocity_m_per_s: [vx as f32, vy as f32, 0.0],
            yaw_speed_rad_per_s: wz as f32,
            ..HighState::default()
        };
        let yaw = heading + yaw_offset;
        state.imu.quaternion_wxyz = quaternion_zyx(roll, pitch, yaw).map(|q| q as f32);
        // The IMU reports yaw wrapped to (−π, π]; the model's stays continuous.
        state.imu.rpy_rad = [roll, pitch, yaw.sin().atan2(yaw.cos())].map(|a| a as f32);
        // Euler rates for the body's angular velocity: the pose stays
        // within ±0.75 rad, where the difference is second order.
        state.imu.gyroscope_rad_per_s = [rate(0), rate(1), wz + rate(2)].map(|w| w as f32);
        // Standing still, the accelerometer reads gravity in the body frame.
        let g = body::GRAVITY_M_PER_S2;
        let gravity = [
            -g * pitch.sin(),
            g * roll.sin() * pitch.cos(),
            g * roll.cos() * pitch.cos(),
        ];
        let noise = unit_noise::<3>(self.readings, 0);
        state.imu.accelerometer_m_per_s2 =
            std::array::from_fn(|i| (gravity[i] + ACCEL_NOISE_M_PER_S2 * noise[i]) as f32);
        state.imu.temperature_c = IMU_TEMPERATURE_C;
        body::write(
            &mut state,
            body_height_m,
            rate(3),
            self.mode == Mode::DAMPING,
            walking,
            unit_noise::<4>(self.readings, 1),
        );
        state
    }
}

/// The gait a walk command walks in: the commanded one when comm.h names
/// it (1 trot … 4 trot obstacle), else trot. Gait 0 is "idle", no gait to
/// walk at a velocity with; what a Go1 does with it is not documented, and
/// reporting a robot that walks in gait 0 would be no truer, so the
/// stand-in walks in the Go1's default gait, the one Tandem sends.
fn walking_gait(commanded: Gait) -> Gait {
    if (Gait::TROT.0..=Gait::TROT_OBSTACLE.0).contains(&commanded.0) {
        commanded
    } else {
        Gait::TROT
    }
}

/// Velocity limits of a gait (comm.h, go1 3.8.x, HighCmd).
struct GaitLimits {
    vx_m_per_s: (f32, f32),
    vy_m_per_s: f32,
    yaw_speed_rad_per_s: f32,
}

impl GaitLimits {
    /// Running and stairs have their own ranges; trot and trot obstacle
    /// (for which comm.h gives none) the trot's.
    fn of(gait: Gait) -> Self {
        match gait {
            Gait::TROT_RUNNING => Self {
                vx_m_per_s: (-2.5, 3.5),
                vy_m_per_s: 1.0,
                yaw_speed_rad_per_s: 4.0,
            },
            Gait::CLIMB_STAIR => Self {
                vx_m_per_s: (-0.2, 0.25),
                vy_m_per_s: 0.15,
                yaw_speed_rad_per_s: 0.7,
            },
            _ => Self {
                vx_m_per_s: (VX_MIN_M_PER_S, VX_MAX_M_PER_S),
                vy_m_per_s: VY_MAX_M_PER_S,
                yaw_speed_rad_per_s: YAW_SPEED_MAX_RAD_PER_S,
            },
        }
    }
}

/// The unit quaternion (w, x, y, z) of body roll, pitch, yaw (Z-Y-X, the
/// IMU's `rpy`).
fn quaternion_zyx(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (0.5 * roll).sin_cos();
    let (sp, cp) = (0.5 * pitch).sin_cos();
    let (sy, cy) = (0.5 * yaw).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

/// `N` uniform numbers in [−1, 1] for reading `n` of sensor `stream`
/// (splitmix64: deterministic, so runs repeat bit for bit; the streams
/// differ so two sensors do not move together).
fn unit_noise<const N: usize>(n: u64, stream: u64) -> [f64; N] {
    let mut x = n ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
    std::array::from_fn(|_| {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // 53 bits of a uniform u64
        let unit = (z >> 11) as f64 / (1u64 << 53) as f64;
        2.0 * unit - 1.0
    })
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod stand_tests;
