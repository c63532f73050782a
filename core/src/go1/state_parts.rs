//! Sub-structures of `HighState`: IMU, motor and battery (SDK comm.h).

use super::wire::{Reader, Writer};

/// Length of one encoded [`MotorState`], in bytes.
pub(crate) const MOTOR_STATE_LEN: usize = 38;
/// Length of an encoded [`Imu`], in bytes.
pub(crate) const IMU_LEN: usize = 53;
/// Length of an encoded [`BmsState`], in bytes.
pub(crate) const BMS_STATE_LEN: usize = 34;

/// IMU block of `HighState` (`IMU`, 53 bytes from offset 22).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Imu {
    /// Orientation quaternion (w, x, y, z), normalised.
    pub quaternion_wxyz: [f32; 4],
    /// Angular velocity, rad/s, body frame.
    pub gyroscope_rad_per_s: [f32; 3],
    /// Specific force, m/s², body frame.
    pub accelerometer_m_per_s2: [f32; 3],
    /// Roll, pitch, yaw, rad (offset 62 in `HighState`).
    pub rpy_rad: [f32; 3],
    /// IMU temperature, °C.
    pub temperature_c: i8,
}

impl Imu {
    pub(crate) fn read(r: &mut Reader<'_>) -> Self {
        Self {
            quaternion_wxyz: r.f32s(),
            gyroscope_rad_per_s: r.f32s(),
            accelerometer_m_per_s2: r.f32s(),
            rpy_rad: r.f32s(),
            temperature_c: r.i8(),
        }
    }

    pub(crate) fn write(&self, w: &mut Writer<'_>) {
        w.f32s(&self.quaternion_wxyz);
        w.f32s(&self.gyroscope_rad_per_s);
        w.f32s(&self.accelerometer_m_per_s2);
        w.f32s(&self.rpy_rad);
        w.i8(self.temperature_c);
    }
}

/// One joint motor's state (`MotorState`, 38 bytes; 20 of them from 75).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotorState {
    /// Motor's current mode byte.
    pub mode: u8,
    /// Joint angle, rad.
    pub q_rad: f32,
    /// Joint speed, rad/s.
    pub dq_rad_per_s: f32,
    /// Joint acceleration, rad/s².
    pub ddq_rad_per_s2: f32,
    /// Estimated output torque, N·m.
    pub tau_est_nm: f32,
    /// Raw (unfiltered) joint angle, rad.
    pub q_raw_rad: f32,
    /// Raw joint speed, rad/s.
    pub dq_raw_rad_per_s: f32,
    /// Raw joint acceleration, rad/s².
    pub ddq_raw_rad_per_s2: f32,
    /// Motor temperature, °C.
    pub temperature_c: i8,
    /// `reserve[2]`.
    pub reserve: [u32; 2],
}

impl MotorState {
    pub(crate) fn read(r: &mut Reader<'_>) -> Self {
        Self {
            mode: r.u8(),
            q_rad: r.f32(),
            dq_rad_per_s: r.f32(),
            ddq_rad_per_s2: r.f32(),
            tau_est_nm: r.f32(),
            q_raw_rad: r.f32(),
            dq_raw_rad_per_s: r.f32(),
            ddq_raw_rad_per_s2: r.f32(),
            temperature_c: r.i8(),
            reserve: r.u32s(),
        }
    }

    pub(crate) fn write(&self, w: &mut Writer<'_>) {
        w.u8(self.mode);
        w.f32(self.q_rad);
        w.f32(self.dq_rad_per_s);
        w.f32(self.ddq_rad_per_s2);
        w.f32(self.tau_est_nm);
        w.f32(self.q_raw_rad);
        w.f32(self.dq_raw_rad_per_s);
        w.f32(self.ddq_raw_rad_per_s2);
        w.i8(self.temperature_c);
        w.u32s(&self.reserve);
    }
}

/// Battery management state (`BmsState`, 34 bytes from offset 835).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BmsState {
    /// Firmware version, major.
    pub version_h: u8,
    /// Firmware version, minor.
    pub version_l: u8,
    /// Status byte (0x00 wakeup, 0x03 discharge, …; raw).
    pub status: u8,
    /// State of charge, percent (1–100).
    pub soc_percent: u8,
    /// Current, mA (negative while discharging).
    pub current_ma: i32,
    /// Charge cycle count.
    pub cycle: u16,
    /// Battery temperatures, °C.
    pub bq_ntc_c: [i8; 2],
    /// BMS MCU temperatures, °C.
    pub mcu_ntc_c: [i8; 2],
    /// Cell voltages, mV.
    pub cell_voltage_mv: [u16; 10],
}

impl BmsState {
    pub(crate) fn read(r: &mut Reader<'_>) -> Self {
        Self {
            version_h: r.u8(),
            version_l: r.u8(),
            status: r.u8(),
            soc_percent: r.u8(),
            current_ma: r.i32(),
            cycle: r.u16(),
            bq_ntc_c: [r.i8(), r.i8()],
            mcu_ntc_c: [r.i8(), r.i8()],
            cell_voltage_mv: std::array::from_fn(|_| r.u16()),
        }
    }

    pub(crate) fn write(&self, w: &mut Writer<'_>) {
        w.u8(self.version_h);
        w.u8(self.version_l);
        w.u8(self.status);
        w.u8(self.soc_percent);
        w.i32(self.current_ma);
        w.u16(self.cycle);
        for &t in self.bq_ntc_c.iter().chain(&self.mcu_ntc_c) {
            w.i8(t);
        }
        for &mv in &self.cell_voltage_mv {
            w.u16(mv);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn written_len(write: impl Fn(&mut Writer<'_>)) -> usize {
        let mut buffer = [0u8; 64];
        let mut w = Writer::new(&mut buffer);
        write(&mut w);
        w.offset()
    }

    #[test]
    fn parts_have_the_sdk_sizes() {
        assert_eq!(written_len(|w| Imu::default().write(w)), IMU_LEN);
        assert_eq!(
            written_len(|w| MotorState::default().write(w)),
            MOTOR_STATE_LEN
        );
        assert_eq!(written_len(|w| BmsState::default().write(w)), BMS_STATE_LEN);
    }

    #[test]
    fn bms_fields_sit_at_their_offsets() {
        let bms = BmsState {
            soc_percent: 87,
            current_ma: -2000,
            cell_voltage_mv: [4100; 10],
            ..BmsState::default()
        };
        let mut buffer = [0u8; BMS_STATE_LEN];
        bms.write(&mut Writer::new(&mut buffer));
        assert_eq!(buffer[3], 87);
        assert_eq!(&buffer[4..8], &(-2000i32).to_le_bytes());
        assert_eq!(&buffer[14..16], &4100u16.to_le_bytes());
        assert_eq!(BmsState::read(&mut Reader::new(&buffer)), bms);
    }
}
