//! `HighState`: the 1087-byte high-level state the Go1 sends back.

use super::crc::CrcForm;
use super::error::Go1Error;
use super::freshness::StateFingerprint;
use super::mode::{Gait, Mode};
use super::state_parts::{BMS_STATE_LEN, BmsState, IMU_LEN, Imu, MOTOR_STATE_LEN, MotorState};
use super::wire::{Reader, Writer};
use super::{HEAD, check_packet_crc, seal_packet};

/// Length of an encoded `HighState`, in bytes.
pub const HIGH_STATE_LEN: usize = 1087;
/// Number of motor states in the packet (12 joints used, 20 slots).
const MOTOR_COUNT: usize = 20;

/// Offsets of DESIGN.md §5, checked by the codec in debug builds.
pub(crate) mod offset {
    pub(crate) const IMU: usize = 22;
    pub(crate) const MOTOR_STATE: usize = 75;
    pub(crate) const BMS: usize = 835;
    pub(crate) const FOOT_FORCE: usize = 869;
    pub(crate) const MODE: usize = 885;
    pub(crate) const POSITION: usize = 895;
    pub(crate) const FOOT_POSITION: usize = 943;
    pub(crate) const WIRELESS_REMOTE: usize = 1039;
    pub(crate) const CRC: usize = 1083;
}

// The parts' sizes must tile the DESIGN.md §5 offsets.
const _: () = assert!(offset::MOTOR_STATE == offset::IMU + IMU_LEN);
const _: () = assert!(offset::BMS == offset::MOTOR_STATE + MOTOR_COUNT * MOTOR_STATE_LEN);
const _: () = assert!(offset::FOOT_FORCE == offset::BMS + BMS_STATE_LEN);
const _: () = assert!(offset::CRC + 4 == HIGH_STATE_LEN);

/// A foot whose `footForce` reads above this (the sensor's raw units) is
/// taken to be on the ground. The SDK gives no threshold and the raw
/// reading of a foot in the air is a few units, of a loaded one a hundred
/// or more; check it on your robot (docs/hardware.md).
pub const FOOT_CONTACT_MIN_RAW: i16 = 20;

/// Which feet (FR, FL, RR, RL, the SDK's order) are on the ground, by
/// [`FOOT_CONTACT_MIN_RAW`].
#[must_use]
pub fn foot_contact(foot_force: [i16; 4]) -> [bool; 4] {
    foot_force.map(|f| f > FOOT_CONTACT_MIN_RAW)
}

/// High-level state (SDK comm.h `HighState`, go1 3.8.x), field by field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighState {
    /// `levelFlag` `[2]`.
    pub level_flag: u8,
    /// `frameReserve` `[3]`.
    pub frame_reserve: u8,
    /// `SN` `[4..12]`.
    pub serial_number: [u32; 2],
    /// `version` `[12..20]`.
    pub version: [u32; 2],
    /// `bandWidth` `[20..22]`.
    pub band_width: u16,
    /// `imu` `[22..75]`.
    pub imu: Imu,
    /// `motorState` `[75..835]`, 20 slots of 38 bytes.
    pub motor_state: [MotorState; MOTOR_COUNT],
    /// `bms` `[835..869]`.
    pub bms: BmsState,
    /// `footForce` `[869]`, raw sensor units.
    pub foot_force: [i16; 4],
    /// `footForceEst` `[877]`, raw units.
    pub foot_force_est: [i16; 4],
    /// `mode` `[885]`: the mode the robot is in.
    pub mode: Mode,
    /// `progress` `[886]` of the current motion (dance etc.).
    pub progress: f32,
    /// `gaitType` `[890]`.
    pub gait: Gait,
    /// `footRaiseHeight` `[891]`, m.
    pub foot_raise_height_m: f32,
    /// `position` `[895]`, odometry in the world frame (drifts), m.
    pub position_m: [f32; 3],
    /// `bodyHeight` `[907]`, m.
    pub body_height_m: f32,
    /// `velocity` `[911]`: forward, sideways, vertical, m/s, body frame.
    pub velocity_m_per_s: [f32; 3],
    /// `yawSpeed` `[923]`, rad/s.
    pub yaw_speed_rad_per_s: f32,
    /// `rangeObstacle` `[927]`, distances to obstacles, m.
    pub range_obstacle_m: [f32; 4],
    /// `footPosition2Body` `[943]`, four feet (x, y, z), m, body frame.
    pub foot_position_m: [[f32; 3]; 4],
    /// `footSpeed2Body` `[991]`, four feet (x, y, z), m/s, body frame.
    pub foot_speed_m_per_s: [[f32; 3]; 4],
    /// `wirelessRemote` `[1039..1079]`, raw.
    pub wireless_remote: [u8; 40],
    /// `reserve` `[1079..1083]`.
    pub reserve: u32,
}

impl Default for HighState {
    /// All zeros with the high-level flag.
    fn default() -> Self {
        Self {
            level_flag: super::HIGH_LEVEL_FLAG,
            frame_reserve: 0,
            serial_number: [0; 2],
            version: [0; 2],
            band_width: 0,
            imu: Imu::default(),
            motor_state: [MotorState::default(); MOTOR_COUNT],
            bms: BmsState::default(),
            foot_force: [0; 4],
            foot_force_est: [0; 4],
            mode: Mode::IDLE,
            progress: 0.0,
            gait: Gait::IDLE,
            foot_raise_height_m: 0.0,
            position_m: [0.0; 3],
            body_height_m: 0.0,
            velocity_m_per_s: [0.0; 3],
            yaw_speed_rad_per_s: 0.0,
            range_obstacle_m: [0.0; 4],
            foot_position_m: [[0.0; 3]; 4],
            foot_speed_m_per_s: [[0.0; 3]; 4],
            wireless_remote: [0; 40],
            reserve: 0,
        }
    }
}

impl HighState {
    /// The packed little-endian packet, head `FE EF`, CRC in `crc_form` at
    /// `[1083..1087]`. Used by the fake robot peer.
    #[must_use]
    pub fn encode(&self, crc_form: CrcForm) -> [u8; HIGH_STATE_LEN] {
        let mut packet = [0u8; HIGH_STATE_LEN];
        let mut w = Writer::new(&mut packet);
        w.bytes(&HEAD);
        w.u8(self.level_flag);
        w.u8(self.frame_reserve);
        w.u32s(&self.serial_number);
        w.u32s(&self.version);
        w.u16(self.band_width);
        debug_assert_eq!(w.offset(), offset::IMU);
        self.imu.write(&mut w);
        debug_assert_eq!(w.offset(), offset::MOTOR_STATE);
        for motor in &self.motor_state {
            motor.write(&mut w);
        }
        debug_assert_eq!(w.offset(), offset::BMS);
        self.bms.write(&mut w);
        debug_assert_eq!(w.offset(), offset::FOOT_FORCE);
        for &force in self.foot_force.iter().chain(&self.foot_force_est) {
            w.i16(force);
        }
        debug_assert_eq!(w.offset(), offset::MODE);
        w.u8(self.mode.0);
        w.f32(self.progress);
        w.u8(self.gait.0);
        w.f32(self.foot_raise_height_m);
        debug_assert_eq!(w.offset(), offset::POSITION);
        w.f32s(&self.position_m);
        w.f32(self.body_height_m);
        w.f32s(&self.velocity_m_per_s);
        w.f32(self.yaw_speed_rad_per_s);
        w.f32s(&self.range_obstacle_m);
        debug_assert_eq!(w.offset(), offset::FOOT_POSITION);
        for foot in self.foot_position_m.iter().chain(&self.foot_speed_m_per_s) {
            w.f32s(foot);
        }
        debug_assert_eq!(w.offset(), offset::WIRELESS_REMOTE);
        w.bytes(&self.wireless_remote);
        w.u32(self.reserve);
        debug_assert_eq!(w.offset(), offset::CRC);
        seal_packet(&mut packet, crc_form);
        packet
    }

    /// Parses a packet: exactly 1087 bytes, head `FE EF`, CRC in plain or
    /// encrypted form (the SDK accepts both on HighState).
    ///
    /// # Errors
    /// [`Go1Error::WrongLength`], [`Go1Error::BadHead`] or
    /// [`Go1Error::BadCrc`], checked in that order.
    pub fn decode(bytes: &[u8]) -> Result<Self, Go1Error> {
        Self::decode_with_crc_form(bytes).map(|(state, _)| state)
    }

    /// Like [`HighState::decode`], and also says which CRC form the packet
    /// carried (so a peer can answer in kind).
    ///
    /// # Errors
    /// As [`HighState::decode`].
    pub fn decode_with_crc_form(bytes: &[u8]) -> Result<(Self, CrcForm), Go1Error> {
        Self::decode_with_fingerprint(bytes).map(|(state, form, _)| (state, form))
    }

    /// Like [`HighState::decode_with_crc_form`], and also the packet's
    /// [`StateFingerprint`], for telling a fresh state from a repeat
    /// ([`super::Freshness`]) at no extra CRC pass.
    ///
    /// # Errors
    /// As [`HighState::decode`].
    pub fn decode_with_fingerprint(
        bytes: &[u8],
    ) -> Result<(Self, CrcForm, StateFingerprint), Go1Error> {
        let (crc_form, plain_crc) = check_packet_crc(bytes, HIGH_STATE_LEN)?;
        let fingerprint = StateFingerprint::of(bytes, plain_crc);
        let mut r = Reader::new(bytes);
        let _head: [u8; 2] = r.bytes();
        let state = Self {
            level_flag: r.u8(),
            frame_reserve: r.u8(),
            serial_number: r.u32s(),
            version: r.u32s(),
            band_width: r.u16(),
            imu: Imu::read(&mut r),
            motor_state: std::array::from_fn(|_| MotorState::read(&mut r)),
            bms: BmsState::read(&mut r),
            foot_force: std::array::from_fn(|_| r.i16()),
            foot_force_est: std::array::from_fn(|_| r.i16()),
            mode: Mode(r.u8()),
            progress: r.f32(),
            gait: Gait(r.u8()),
            foot_raise_height_m: r.f32(),
            position_m: r.f32s(),
            body_height_m: r.f32(),
            velocity_m_per_s: r.f32s(),
            yaw_speed_rad_per_s: r.f32(),
            range_obstacle_m: r.f32s(),
            foot_position_m: std::array::from_fn(|_| r.f32s()),
            foot_speed_m_per_s: std::array::from_fn(|_| r.f32s()),
            wireless_remote: r.bytes(),
            reserve: r.u32(),
        };
        debug_assert_eq!(r.offset(), offset::CRC);
        Ok((state, crc_form, fingerprint))
    }
}

#[cfg(test)]
mod tests;
