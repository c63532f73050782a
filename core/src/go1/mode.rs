//! `mode` and `gaitType` bytes of the high-level protocol.
//!
//! Newtypes over the raw byte rather than enums: the robot reports modes
//! this crate does not name, and decoding must keep them.

use serde::{Deserialize, Serialize};

/// High-level `mode` byte (SDK comm.h, go1 3.8.x).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Mode(pub u8);

impl Mode {
    /// 0: idle, the robot stands in its default posture.
    pub const IDLE: Self = Self(0);
    /// Alias of [`Mode::IDLE`]: what Tandem sends to stop.
    pub const STAND: Self = Self(0);
    /// 1: force stand, body pose from `euler` and `body_height`.
    pub const FORCE_STAND: Self = Self(1);
    /// 2: walk at the target `velocity` and `yaw_speed`.
    pub const WALK: Self = Self(2);
    /// 5: position stand down.
    pub const STAND_DOWN: Self = Self(5);
    /// 6: position stand up.
    pub const STAND_UP: Self = Self(6);
    /// 7: damping, the joints go soft and the robot sinks down.
    pub const DAMPING: Self = Self(7);
    /// 8: recovery stand.
    pub const RECOVERY_STAND: Self = Self(8);
}

/// Body speed (m/s) and yaw rate (rad/s) within which a robot counts as
/// still: the bound DESIGN §8 puts on what one corrupted input may move it.
pub const STILL_SPEED: f32 = 0.05;

impl Mode {
    /// Whether a robot reporting this mode, body `velocity` (m/s) and
    /// `yaw_speed` (rad/s) stands: idle, force stand, or walk marking time
    /// in place (what `--stand zero-walk` sends), each within
    /// [`STILL_SPEED`]. Lying down, damping, standing up or recovering is
    /// not standing: a walk command sent then is one the robot is not
    /// ready to take, which is why leaving shadow mode asks for it.
    #[must_use]
    pub fn standing(self, velocity: [f32; 3], yaw_speed: f32) -> bool {
        let still = velocity[0].hypot(velocity[1]) <= STILL_SPEED && yaw_speed.abs() <= STILL_SPEED;
        matches!(self, Self::IDLE | Self::FORCE_STAND | Self::WALK) && still
    }
}

/// High-level `gaitType` byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Gait(pub u8);

impl Gait {
    /// 0: idle.
    pub const IDLE: Self = Self(0);
    /// 1: trot, the gait Tandem walks with.
    pub const TROT: Self = Self(1);
    /// 2: trot running.
    pub const TROT_RUNNING: Self = Self(2);
    /// 3: climb stairs.
    pub const CLIMB_STAIR: Self = Self(3);
    /// 4: trot over obstacles.
    pub const TROT_OBSTACLE: Self = Self(4);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standing_is_a_still_robot_in_a_standing_mode() {
        for mode in [Mode::IDLE, Mode::FORCE_STAND, Mode::WALK] {
            assert!(mode.standing([0.0, 0.01, 0.0], 0.02), "{mode:?}");
            assert!(!mode.standing([0.2, 0.0, 0.0], 0.0), "{mode:?} walking");
            assert!(!mode.standing([0.0; 3], 0.3), "{mode:?} turning");
            assert!(!mode.standing([f32::NAN, 0.0, 0.0], 0.0), "{mode:?} NaN");
        }
        for mode in [
            Mode::STAND_DOWN,
            Mode::STAND_UP,
            Mode::DAMPING,
            Mode::RECOVERY_STAND,
        ] {
            assert!(!mode.standing([0.0; 3], 0.0), "{mode:?}");
        }
    }
}
