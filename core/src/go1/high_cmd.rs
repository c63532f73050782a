//! `HighCmd`: the 129-byte high-level command sent to the Go1.

use super::crc::CrcForm;
use super::error::Go1Error;
use super::mode::{Gait, Mode};
use super::wire::{Reader, Writer};
use super::{HEAD, check_packet, seal_packet};

/// Length of an encoded `HighCmd`, in bytes.
pub const HIGH_CMD_LEN: usize = 129;
/// Offset of `bms` (BmsCmd: `off` then 3 reserve bytes). 0xA5 at this byte
/// switches the battery off, so [`HighCmd::encode`] always writes zeros here.
pub(crate) const BMS_OFFSET: usize = 65;
/// Length of the `bms` block, in bytes.
const BMS_LEN: usize = 4;

/// Go1 trot limit: slowest forward velocity (backwards), m/s.
pub const VX_MIN_M_PER_S: f32 = -1.1;
/// Go1 trot limit: fastest forward velocity, m/s.
pub const VX_MAX_M_PER_S: f32 = 1.5;
/// Go1 trot limit: largest sideways speed, either direction, m/s.
pub const VY_MAX_M_PER_S: f32 = 1.0;
/// Go1 trot limit: largest yaw rate, either direction, rad/s.
pub const YAW_SPEED_MAX_RAD_PER_S: f32 = 4.0;

/// High-level command (SDK comm.h `HighCmd`, go1 3.8.x), field by field.
///
/// The battery-management byte `bms.off` has no field on purpose: encoding
/// always writes zeros at bytes 65..69, so no value of this struct can
/// switch the battery off. Decoding ignores those bytes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighCmd {
    /// `levelFlag` `[2]`: [`super::HIGH_LEVEL_FLAG`] on EDU dogs, 0x00 on some others.
    pub level_flag: u8,
    /// `frameReserve` `[3]`.
    pub frame_reserve: u8,
    /// `SN` `[4..12]`.
    pub serial_number: [u32; 2],
    /// `version` `[12..20]`.
    pub version: [u32; 2],
    /// `bandWidth` `[20..22]`.
    pub band_width: u16,
    /// `mode` `[22]`.
    pub mode: Mode,
    /// `gaitType` `[23]`.
    pub gait: Gait,
    /// `speedLevel` `[24]` (used by walk modes 3/4 only).
    pub speed_level: u8,
    /// `footRaiseHeight` `[25]`, change from the default, m.
    pub foot_raise_height_m: f32,
    /// `bodyHeight` `[29]`, change from the default, m.
    pub body_height_m: f32,
    /// `position` `[33]`, target for mode 3, m, odometry frame.
    pub position_m: [f32; 2],
    /// `euler` `[41]`, body roll, pitch, yaw for mode 1, rad.
    pub euler_rad: [f32; 3],
    /// `velocity` `[53]`, forward and sideways target for mode 2, m/s, body frame.
    pub velocity_m_per_s: [f32; 2],
    /// `yawSpeed` `[61]`, target yaw rate for mode 2, rad/s.
    pub yaw_speed_rad_per_s: f32,
    /// `led` `[69..81]`, four RGB triples.
    pub led_rgb: [[u8; 3]; 4],
    /// `wirelessRemote` `[81..121]`, raw.
    pub wireless_remote: [u8; 40],
    /// `reserve` `[121..125]`.
    pub reserve: u32,
}

impl Default for HighCmd {
    /// All zeros with the high-level flag: idle (stand), no motion.
    fn default() -> Self {
        Self {
            level_flag: super::HIGH_LEVEL_FLAG,
            frame_reserve: 0,
            serial_number: [0; 2],
            version: [0; 2],
            band_width: 0,
            mode: Mode::IDLE,
            gait: Gait::IDLE,
            speed_level: 0,
            foot_raise_height_m: 0.0,
            body_height_m: 0.0,
            position_m: [0.0; 2],
            euler_rad: [0.0; 3],
            velocity_m_per_s: [0.0; 2],
            yaw_speed_rad_per_s: 0.0,
            led_rgb: [[0; 3]; 4],
            wireless_remote: [0; 40],
            reserve: 0,
        }
    }
}

/// `value` clamped to `[min, max]`, or 0 when it is not finite.
pub(crate) fn clamp_finite(value: f32, min: f32, max: f32) -> f32 {
    if value.is_finite() {
        value.clamp(min, max)
    } else {
        0.0
    }
}

/// 0 for a non-finite value, else the value.
fn finite_or_zero(value: f32) -> f32 {
    if value.is_finite() { value } else { 0.0 }
}

impl HighCmd {
    /// Trot (mode 2, gait 1) at the given body-frame velocity, clamped to the
    /// Go1 trot limits; non-finite inputs become 0.
    #[must_use]
    pub fn walk(
        vx_m_per_s: f32,
        vy_m_per_s: f32,
        yaw_speed_rad_per_s: f32,
        level_flag: u8,
    ) -> Self {
        Self {
            level_flag,
            mode: Mode::WALK,
            gait: Gait::TROT,
            velocity_m_per_s: [vx_m_per_s, vy_m_per_s],
            yaw_speed_rad_per_s,
            ..Self::default()
        }
        .limited()
    }

    /// Stand still (mode 0), zero velocity: what to send on every stop.
    #[must_use]
    pub fn stand(level_flag: u8) -> Self {
        Self {
            level_flag,
            ..Self::default()
        }
    }

    /// Damping (mode 7): the joints go soft and the robot sinks down.
    #[must_use]
    pub fn damping(level_flag: u8) -> Self {
        Self {
            level_flag,
            mode: Mode::DAMPING,
            ..Self::default()
        }
    }

    /// This command with every float finite (non-finite become 0) and the
    /// velocity and yaw rate clamped to the Go1 trot limits.
    #[must_use]
    pub fn limited(mut self) -> Self {
        let [vx, vy] = self.velocity_m_per_s;
        self.velocity_m_per_s = [
            clamp_finite(vx, VX_MIN_M_PER_S, VX_MAX_M_PER_S),
            clamp_finite(vy, -VY_MAX_M_PER_S, VY_MAX_M_PER_S),
        ];
        self.yaw_speed_rad_per_s = clamp_finite(
            self.yaw_speed_rad_per_s,
            -YAW_SPEED_MAX_RAD_PER_S,
            YAW_SPEED_MAX_RAD_PER_S,
        );
        self.foot_raise_height_m = finite_or_zero(self.foot_raise_height_m);
        self.body_height_m = finite_or_zero(self.body_height_m);
        self.position_m = self.position_m.map(finite_or_zero);
        self.euler_rad = self.euler_rad.map(finite_or_zero);
        self
    }

    /// The packed little-endian packet, head `FE EF`, plain CRC at `[125..129]`.
    ///
    /// Fields go out as they are (use [`HighCmd::limited`] or the
    /// constructors to clamp); `bms` `[65..69]` is always zero.
    #[must_use]
    pub fn encode(&self) -> [u8; HIGH_CMD_LEN] {
        let mut packet = [0u8; HIGH_CMD_LEN];
        let mut w = Writer::new(&mut packet);
        w.bytes(&HEAD);
        w.u8(self.level_flag);
        w.u8(self.frame_reserve);
        w.u32s(&self.serial_number);
        w.u32s(&self.version);
        w.u16(self.band_width);
        w.u8(self.mode.0);
        w.u8(self.gait.0);
        w.u8(self.speed_level);
        w.f32(self.foot_raise_height_m);
        w.f32(self.body_height_m);
        w.f32s(&self.position_m);
        w.f32s(&self.euler_rad);
        w.f32s(&self.velocity_m_per_s);
        w.f32(self.yaw_speed_rad_per_s);
        debug_assert_eq!(w.offset(), BMS_OFFSET);
        w.bytes(&[0u8; BMS_LEN]);
        for rgb in &self.led_rgb {
            w.bytes(rgb);
        }
        w.bytes(&self.wireless_remote);
        w.u32(self.reserve);
        debug_assert_eq!(w.offset(), HIGH_CMD_LEN - 4);
        seal_packet(&mut packet, CrcForm::Plain);
        packet
    }

    /// Parses a packet: exactly 129 bytes, head `FE EF`, CRC in plain or
    /// encrypted form. `bms` `[65..69]` is ignored.
    ///
    /// # Errors
    /// [`Go1Error::WrongLength`], [`Go1Error::BadHead`] or
    /// [`Go1Error::BadCrc`], checked in that order.
    pub fn decode(bytes: &[u8]) -> Result<Self, Go1Error> {
        check_packet(bytes, HIGH_CMD_LEN)?;
        let mut r = Reader::new(bytes);
        let _head: [u8; 2] = r.bytes();
        let mut cmd = Self {
            level_flag: r.u8(),
            frame_reserve: r.u8(),
            serial_number: r.u32s(),
            version: r.u32s(),
            band_width: r.u16(),
            mode: Mode(r.u8()),
            gait: Gait(r.u8()),
            speed_level: r.u8(),
            foot_raise_height_m: r.f32(),
            body_height_m: r.f32(),
            position_m: r.f32s(),
            euler_rad: r.f32s(),
            velocity_m_per_s: r.f32s(),
            yaw_speed_rad_per_s: r.f32(),
            ..Self::default()
        };
        debug_assert_eq!(r.offset(), BMS_OFFSET);
        let _bms: [u8; BMS_LEN] = r.bytes();
        cmd.led_rgb = std::array::from_fn(|_| r.bytes());
        cmd.wireless_remote = r.bytes();
        cmd.reserve = r.u32();
        Ok(cmd)
    }
}

#[cfg(test)]
mod tests;
