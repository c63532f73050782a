//! Unitree Go1 high-level UDP protocol (DESIGN.md §5): packed little-endian
//! `HighCmd` (129 bytes, to the robot) and `HighState` (1087 bytes, from
//! it), the SDK's CRC, and [`FakeGo1`], a pure model of the robot for a
//! local stand-in peer. No I/O here: bytes in, bytes out.
//!
//! ```
//! use tandem_core::go1::{HighCmd, HIGH_LEVEL_FLAG};
//!
//! let cmd = HighCmd::walk(0.3, 0.0, 0.5, HIGH_LEVEL_FLAG);
//! let packet = cmd.encode();
//! assert_eq!(&packet[..3], &[0xFE, 0xEF, 0xEE]);
//! assert_eq!(HighCmd::decode(&packet), Ok(cmd));
//! ```

mod crc;
mod error;
mod fake_robot;
mod freshness;
mod high_cmd;
mod high_state;
mod mode;
mod state_parts;
mod wire;

#[cfg(test)]
mod proptests;

pub use crc::{CrcForm, crc32_words, decrypt_crc, encrypt_crc, packet_crc};
pub use error::Go1Error;
pub use fake_robot::FakeGo1;
pub use freshness::{Freshness, RECENT_STATES, StateFingerprint};
pub use high_cmd::{
    HIGH_CMD_LEN, HighCmd, VX_MAX_M_PER_S, VX_MIN_M_PER_S, VY_MAX_M_PER_S, YAW_SPEED_MAX_RAD_PER_S,
};
pub use high_state::{FOOT_CONTACT_MIN_RAW, HIGH_STATE_LEN, HighState, foot_contact};
pub use mode::{Gait, Mode, STILL_SPEED};
pub use state_parts::{BmsState, Imu, MotorState};

/// The two bytes every Go1 packet starts with.
pub const HEAD: [u8; 2] = [0xFE, 0xEF];

/// `levelFlag` of high-level control (EDU firmware). Some non-EDU dogs want
/// 0x00 instead, so it is a setting, not baked into the codec.
pub const HIGH_LEVEL_FLAG: u8 = 0xEE;

/// Checks a packet's length, head and CRC (plain or encrypted), and says
/// which CRC form it carried.
fn check_packet(bytes: &[u8], expected_len: usize) -> Result<CrcForm, Go1Error> {
    check_packet_crc(bytes, expected_len).map(|(form, _)| form)
}

/// [`check_packet`], also returning the plain CRC it computed.
fn check_packet_crc(bytes: &[u8], expected_len: usize) -> Result<(CrcForm, u32), Go1Error> {
    if bytes.len() != expected_len {
        return Err(Go1Error::WrongLength {
            expected: expected_len,
            got: bytes.len(),
        });
    }
    let head = [bytes[0], bytes[1]];
    if head != HEAD {
        return Err(Go1Error::BadHead { got: head });
    }
    let crc_offset = expected_len - 4;
    let got = u32::from_le_bytes([
        bytes[crc_offset],
        bytes[crc_offset + 1],
        bytes[crc_offset + 2],
        bytes[crc_offset + 3],
    ]);
    let plain = packet_crc(bytes);
    if got == plain {
        Ok((CrcForm::Plain, plain))
    } else if got == encrypt_crc(plain) {
        Ok((CrcForm::Encrypted, plain))
    } else {
        Err(Go1Error::BadCrc {
            expected: plain,
            got,
        })
    }
}

/// Writes the CRC of `packet` (in `form`) into its last four bytes.
fn seal_packet(packet: &mut [u8], form: CrcForm) {
    let crc = form.apply(packet_crc(packet));
    let crc_offset = packet.len().saturating_sub(4);
    if let Some(dst) = packet.get_mut(crc_offset..) {
        dst.copy_from_slice(&crc.to_le_bytes());
    }
}
