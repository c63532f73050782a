//! Property tests of the Go1 codecs: no input panics (arbitrary bytes of
//! any length, and valid packets cut, extended or with bytes changed), valid
//! packets roundtrip bit for bit, and the freshness window behaves like its
//! model.

use std::collections::VecDeque;

use proptest::prelude::*;

use super::high_cmd::BMS_OFFSET;
use super::{
    CrcForm, Freshness, Gait, HEAD, HIGH_CMD_LEN, HIGH_STATE_LEN, HighCmd, HighState, Mode,
    RECENT_STATES, StateFingerprint, packet_crc,
};

/// A well-formed packet: random body, right head, CRC in `form`.
fn sealed(mut bytes: Vec<u8>, form: CrcForm) -> Vec<u8> {
    bytes[..2].copy_from_slice(&HEAD);
    let crc = form.apply(packet_crc(&bytes));
    let crc_offset = bytes.len() - 4;
    bytes[crc_offset..].copy_from_slice(&crc.to_le_bytes());
    bytes
}

fn crc_form() -> impl Strategy<Value = CrcForm> {
    prop_oneof![Just(CrcForm::Plain), Just(CrcForm::Encrypted)]
}

fn finite_f32() -> impl Strategy<Value = f32> {
    -1.0e6f32..1.0e6
}

prop_compose! {
    fn high_cmd()(
        header in (any::<u8>(), any::<u8>(), any::<[u32; 2]>(), any::<[u32; 2]>(), any::<u16>()),
        modes in (any::<u8>(), any::<u8>(), any::<u8>()),
        heights in (finite_f32(), finite_f32()),
        pose in (prop::array::uniform2(finite_f32()), prop::array::uniform3(finite_f32())),
        twist in (prop::array::uniform2(finite_f32()), finite_f32()),
        led_rgb in any::<[[u8; 3]; 4]>(),
        remote in (any::<[u8; 20]>(), any::<[u8; 20]>()),
        reserve in any::<u32>(),
    ) -> HighCmd {
        let mut wireless_remote = [0u8; 40];
        wireless_remote[..20].copy_from_slice(&remote.0);
        wireless_remote[20..].copy_from_slice(&remote.1);
        HighCmd {
            level_flag: header.0,
            frame_reserve: header.1,
            serial_number: header.2,
            version: header.3,
            band_width: header.4,
            mode: Mode(modes.0),
            gait: Gait(modes.1),
            speed_level: modes.2,
            foot_raise_height_m: heights.0,
            body_height_m: heights.1,
            position_m: pose.0,
            euler_rad: pose.1,
            velocity_m_per_s: twist.0,
            yaw_speed_rad_per_s: twist.1,
            led_rgb,
            wireless_remote,
            reserve,
        }
    }
}

proptest! {
    #[test]
    fn decoders_never_panic_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        let _ = HighCmd::decode(&bytes);
        let _ = HighState::decode(&bytes);
        let _ = HighState::decode_with_fingerprint(&bytes);
    }

    #[test]
    fn decoders_never_panic_on_damaged_valid_packets(
        walk in (finite_f32(), finite_f32(), finite_f32()),
        form in crc_form(),
        cut in 0usize..HIGH_STATE_LEN + 64,
        extra in prop::collection::vec(any::<u8>(), 0..64),
        changes in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
    ) {
        let cmd = HighCmd::walk(walk.0, walk.1, walk.2, 0xEE).encode().to_vec();
        let state = HighState {
            velocity_m_per_s: [walk.0, walk.1, 0.0],
            ..HighState::default()
        }
        .encode(form)
        .to_vec();
        for packet in [cmd, state] {
            // Cut short, or extended with junk, then a few bytes changed.
            let mut bytes = packet.clone();
            bytes.truncate(cut);
            bytes.extend_from_slice(&extra);
            for (at, value) in &changes {
                if !bytes.is_empty() {
                    let i = at.index(bytes.len());
                    bytes[i] = *value;
                }
            }
            let cmd = HighCmd::decode(&bytes);
            let state = HighState::decode_with_fingerprint(&bytes);
            // Only a packet of exactly the right length can ever decode.
            if bytes.len() != HIGH_CMD_LEN {
                prop_assert!(cmd.is_err());
            }
            if bytes.len() != HIGH_STATE_LEN {
                prop_assert!(state.is_err());
            }
        }
    }

    #[test]
    fn freshness_admits_exactly_what_the_window_has_not_seen(
        fingerprints in prop::collection::vec(0u64..1500, 0..3000),
    ) {
        // The model: a queue of the last RECENT_STATES admitted fingerprints.
        let mut model: VecDeque<u64> = VecDeque::new();
        let mut fresh = Freshness::default();
        for fp in fingerprints {
            let expected = !model.contains(&fp);
            prop_assert_eq!(fresh.admit(StateFingerprint(fp)), expected, "{}", fp);
            if expected {
                if model.len() == RECENT_STATES {
                    model.pop_front();
                }
                model.push_back(fp);
            }
        }
    }

    #[test]
    fn decoders_never_panic_on_right_length_bytes(
        cmd in prop::collection::vec(any::<u8>(), HIGH_CMD_LEN),
        state in prop::collection::vec(any::<u8>(), HIGH_STATE_LEN),
    ) {
        let _ = HighCmd::decode(&cmd);
        let _ = HighState::decode(&state);
    }

    #[test]
    fn high_cmd_struct_roundtrips(cmd in high_cmd()) {
        let packet = cmd.encode();
        prop_assert_ne!(packet[BMS_OFFSET], 0xA5);
        prop_assert_eq!(HighCmd::decode(&packet), Ok(cmd));
    }

    #[test]
    fn high_cmd_bytes_roundtrip_except_bms(
        body in prop::collection::vec(any::<u8>(), HIGH_CMD_LEN),
        form in crc_form(),
    ) {
        let packet = sealed(body, form);
        let cmd = HighCmd::decode(&packet);
        prop_assert!(cmd.is_ok(), "{:?}", cmd);
        let reencoded = cmd.map(|c| c.encode()).unwrap_or([0; HIGH_CMD_LEN]);
        // bms is never sent; everything else comes back as it was.
        prop_assert_eq!(&reencoded[BMS_OFFSET..BMS_OFFSET + 4], &[0u8; 4]);
        let mut expected = packet.clone();
        expected[BMS_OFFSET..BMS_OFFSET + 4].fill(0);
        let expected = sealed(expected, CrcForm::Plain);
        prop_assert_eq!(reencoded.to_vec(), expected);
    }

    #[test]
    fn high_state_bytes_roundtrip(
        body in prop::collection::vec(any::<u8>(), HIGH_STATE_LEN),
        form in crc_form(),
    ) {
        let packet = sealed(body, form);
        let decoded = HighState::decode_with_crc_form(&packet);
        prop_assert!(decoded.is_ok(), "{:?}", decoded);
        if let Ok((state, got_form)) = decoded {
            prop_assert_eq!(got_form, form);
            prop_assert_eq!(state.encode(form).to_vec(), packet);
        }
    }

    #[test]
    fn any_single_bit_flip_in_a_covered_byte_is_caught(index in 2usize..124, bit in 0u8..8) {
        let mut packet = HighCmd::walk(0.3, 0.0, 0.5, 0xEE).encode();
        packet[index] ^= 1 << bit;
        prop_assert!(HighCmd::decode(&packet).is_err());
    }
}
