//! The Go1 SDK's CRC32 (DESIGN.md §5).
//!
//! Not the common reflected CRC-32: the SDK feeds little-endian `u32` words
//! most-significant bit first through polynomial 0x04C11DB7, starting from
//! 0xFFFFFFFF, with no reflection and no final xor.

/// Initial value of the CRC register.
const CRC_INIT: u32 = 0xFFFF_FFFF;
/// The generator polynomial (normal, not reflected, form).
const CRC_POLYNOMIAL: u32 = 0x04C1_1DB7;
/// Key of the SDK's "encrypted" CRC form.
const ENCRYPT_KEY: u32 = 0xEDCA_B9DE;

/// Which form of the CRC a packet carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum CrcForm {
    /// The CRC as computed.
    Plain,
    /// `ror32(crc ^ 0xEDCAB9DE, 8)`, which some Go1 firmware sends on HighState.
    Encrypted,
}

impl CrcForm {
    /// Turns a plain CRC into this form.
    #[must_use]
    pub fn apply(self, plain_crc: u32) -> u32 {
        match self {
            Self::Plain => plain_crc,
            Self::Encrypted => encrypt_crc(plain_crc),
        }
    }
}

/// CRC over every whole little-endian `u32` word of `bytes` (a trailing
/// partial word is ignored, as the SDK's word loop does).
#[must_use]
pub fn crc32_words(bytes: &[u8]) -> u32 {
    let mut crc = CRC_INIT;
    for chunk in bytes.chunks_exact(4) {
        let word = u32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]);
        for bit in (0..32).rev() {
            let top_set = crc & 0x8000_0000 != 0;
            crc <<= 1;
            if top_set {
                crc ^= CRC_POLYNOMIAL;
            }
            if (word >> bit) & 1 != 0 {
                crc ^= CRC_POLYNOMIAL;
            }
        }
    }
    crc
}

/// Plain CRC of a whole packet: over its first `len / 4 − 1` words, as the
/// SDK computes it (`crc32_core(ptr, (sizeof(T) >> 2) - 1)`).
#[must_use]
pub fn packet_crc(packet: &[u8]) -> u32 {
    let covered_words = (packet.len() / 4).saturating_sub(1);
    crc32_words(&packet[..covered_words * 4])
}

/// The "encrypted" form of a CRC: `ror32(crc ^ 0xEDCAB9DE, 8)`.
#[must_use]
pub fn encrypt_crc(plain_crc: u32) -> u32 {
    (plain_crc ^ ENCRYPT_KEY).rotate_right(8)
}

/// Inverse of [`encrypt_crc`].
#[must_use]
pub fn decrypt_crc(encrypted_crc: u32) -> u32 {
    encrypted_crc.rotate_left(8) ^ ENCRYPT_KEY
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_words_match_design_vector() {
        assert_eq!(crc32_words(&[0u8; 124]), 0xCF8F_1457);
        assert_eq!(encrypt_crc(0xCF8F_1457), 0x8922_45AD);
        assert_eq!(
            CrcForm::Encrypted.apply(crc32_words(&[0u8; 124])),
            0x8922_45AD
        );
    }

    #[test]
    fn packet_crc_skips_the_last_word() {
        // 128 bytes: the first 31 words (124 bytes) are covered.
        let mut packet = [0u8; 128];
        packet[124..].copy_from_slice(&[1, 2, 3, 4]);
        assert_eq!(packet_crc(&packet), 0xCF8F_1457);
        // A 129-byte HighCmd covers 124 bytes as well; byte 128 is ignored.
        assert_eq!(packet_crc(&[0u8; 129]), 0xCF8F_1457);
    }

    #[test]
    fn trailing_partial_word_is_ignored() {
        assert_eq!(crc32_words(&[0u8; 126]), crc32_words(&[0u8; 124]));
    }

    #[test]
    fn empty_input_leaves_the_initial_value() {
        assert_eq!(crc32_words(&[]), CRC_INIT);
        assert_eq!(packet_crc(&[]), CRC_INIT);
        assert_eq!(packet_crc(&[1, 2, 3]), CRC_INIT);
    }

    #[test]
    fn decrypt_inverts_encrypt() {
        for crc in [0, 1, 0xCF8F_1457, 0xFFFF_FFFF, 0x1234_5678] {
            assert_eq!(decrypt_crc(encrypt_crc(crc)), crc);
        }
    }
}
