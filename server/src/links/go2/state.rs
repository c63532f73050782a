//! What the control thread keeps of a `SportModeState_`: the fields the
//! loop and `GET /api/state` use, and when it arrived (a `Copy` value
//! that crosses the ring without allocating).

use std::time::Instant;

use tandem_core::go2::sport::Mode;
use tandem_core::go2::wire::SportModeState;

/// One state of the robot, as received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Go2State {
    /// When the DDS thread took it (monotonic clock).
    pub received_at: Instant,
    /// The robot's stamp (s): states count as fresh only while it moves.
    pub stamp_s: f64,
    /// The sport mode.
    pub mode: Mode,
    /// 0: none; else the sport service's error.
    pub error_code: u32,
    /// Gait byte.
    pub gait: u8,
    /// Odometry position x, y (m).
    pub position_m: [f32; 2],
    /// IMU roll, pitch, yaw (rad).
    pub rpy_rad: [f32; 3],
    /// Body velocity v_x, v_y (m/s).
    pub velocity_m_per_s: [f32; 2],
    /// Yaw rate (rad/s).
    pub yaw_speed_rad_per_s: f32,
    /// Body height (m).
    pub body_height_m: f32,
    /// Raw foot forces.
    pub foot_force: [i16; 4],
}

impl Go2State {
    /// The state's fields, taken at `received_at`.
    #[must_use]
    pub fn from_wire(s: &SportModeState, received_at: Instant) -> Self {
        Self {
            received_at,
            stamp_s: f64::from(s.stamp.sec) + f64::from(s.stamp.nanosec) * 1e-9,
            mode: Mode(s.mode),
            error_code: s.error_code,
            gait: s.gait_type,
            position_m: [s.position[0], s.position[1]],
            rpy_rad: s.imu_state.rpy,
            velocity_m_per_s: [s.velocity[0], s.velocity[1]],
            yaw_speed_rad_per_s: s.yaw_speed,
            body_height_m: s.body_height,
            foot_force: s.foot_force,
        }
    }

    /// Standing still on its feet ([`Mode::standing`]).
    #[must_use]
    pub fn standing(&self) -> bool {
        let [vx, vy] = self.velocity_m_per_s;
        self.mode.standing([vx, vy, 0.0], self.yaw_speed_rad_per_s)
    }
}
