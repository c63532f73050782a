//! Errors of the Go1 codecs.

/// Why a Go1 packet could not be decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Go1Error {
    /// The datagram is not exactly one packet long.
    #[error("wrong Go1 packet length: expected {expected} bytes, got {got}")]
    WrongLength {
        /// Length of the packet type, in bytes.
        expected: usize,
        /// Length that was received, in bytes.
        got: usize,
    },
    /// The first two bytes are not `FE EF`.
    #[error("bad Go1 packet head: expected [FE, EF], got {got:02X?}")]
    BadHead {
        /// The two bytes found.
        got: [u8; 2],
    },
    /// The CRC carried by the packet matches neither accepted form.
    #[error(
        "bad Go1 packet CRC: computed {expected:#010x} (plain form), packet carries {got:#010x}"
    )]
    BadCrc {
        /// CRC computed over the packet, in its plain form.
        expected: u32,
        /// CRC found in the packet's last four bytes.
        got: u32,
    },
}
