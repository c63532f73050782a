//! Unitree Go1 high-level UDP protocol (DESIGN.md §5): packed little-endian
//! `HighCmd` (129 bytes, to the robot) and `HighState` (1087 bytes, from
//! it), the SDK's CRC. No I/O here: bytes in, bytes out.
//!
//! ```
//! use tandem_core::go1::crc32_words;
//!
//! assert_eq!(crc32_words(&[0u8; 124]), 0xCF8F_1457);
//! ```

mod crc;
mod error;
mod mode;

pub use crc::{CrcForm, crc32_words, decrypt_crc, encrypt_crc, packet_crc};
pub use error::Go1Error;
pub use mode::{Gait, Mode};

/// The two bytes every Go1 packet starts with.
pub const HEAD: [u8; 2] = [0xFE, 0xEF];

/// `levelFlag` of high-level control (EDU firmware). Some non-EDU dogs want
/// 0x00 instead, so it is a setting, not baked into the codec.
pub const HIGH_LEVEL_FLAG: u8 = 0xEE;
