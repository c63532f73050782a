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
