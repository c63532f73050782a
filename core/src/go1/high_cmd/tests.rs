use super::*;
use crate::go1::{HIGH_LEVEL_FLAG, encrypt_crc, packet_crc};

/// The DESIGN.md §5 vector, byte by byte.
fn design_walk_packet() -> [u8; HIGH_CMD_LEN] {
    let mut expected = [0u8; HIGH_CMD_LEN];
    expected[0..3].copy_from_slice(&[0xFE, 0xEF, 0xEE]);
    expected[22] = 2; // mode: walk
    expected[23] = 1; // gaitType: trot
    expected[53..57].copy_from_slice(&[0x9A, 0x99, 0x99, 0x3E]); // 0.3f32
    expected[61..65].copy_from_slice(&[0x00, 0x00, 0x00, 0x3F]); // 0.5f32
    expected[125..129].copy_from_slice(&[0x6D, 0x0A, 0xDD, 0x35]); // 0x35DD0A6D
    expected
}

#[test]
fn walk_encodes_to_the_design_vector() {
    let packet = HighCmd::walk(0.3, 0.0, 0.5, HIGH_LEVEL_FLAG).encode();
    assert_eq!(packet, design_walk_packet());
}

#[test]
fn force_stand_with_leds_encodes_to_golden_bytes() {
    let cmd = HighCmd {
        level_flag: 0x00,
        mode: Mode::FORCE_STAND,
        speed_level: 1,
        body_height_m: -0.0625,
        euler_rad: [0.0, 0.25, 0.0],
        led_rgb: [[255, 0, 0], [0; 3], [0; 3], [0, 0, 255]],
        wireless_remote: std::array::from_fn(|i| match i {
            0 => 0x5A,
            39 => 0x11,
            _ => 0,
        }),
        ..HighCmd::default()
    };
    let mut expected = [0u8; HIGH_CMD_LEN];
    expected[0..2].copy_from_slice(&[0xFE, 0xEF]);
    expected[22] = 1; // mode: force stand
    expected[24] = 1; // speedLevel
    expected[29..33].copy_from_slice(&[0x00, 0x00, 0x80, 0xBD]); // -0.0625f32
    expected[45..49].copy_from_slice(&[0x00, 0x00, 0x80, 0x3E]); // pitch 0.25f32
    expected[69..72].copy_from_slice(&[255, 0, 0]); // led 0
    expected[78..81].copy_from_slice(&[0, 0, 255]); // led 3
    expected[81] = 0x5A; // wirelessRemote first byte
    expected[120] = 0x11; // wirelessRemote last byte
    expected[125..129].copy_from_slice(&[0xCD, 0x92, 0x0B, 0x1A]); // 0x1A0B92CD
    assert_eq!(cmd.encode(), expected);
    assert_eq!(HighCmd::decode(&expected), Ok(cmd));
}

#[test]
fn design_vector_decodes_to_walk() {
    let cmd = HighCmd::decode(&design_walk_packet()).expect("valid packet");
    assert_eq!(cmd, HighCmd::walk(0.3, 0.0, 0.5, HIGH_LEVEL_FLAG));
    assert_eq!(cmd.mode, Mode::WALK);
    assert_eq!(cmd.gait, Gait::TROT);
}

#[test]
fn every_field_roundtrips() {
    let cmd = HighCmd {
        level_flag: 0x12,
        frame_reserve: 0x34,
        serial_number: [0xDEAD_BEEF, 7],
        version: [1, 0x0102_0304],
        band_width: 0x3A2B,
        mode: Mode(13),
        gait: Gait::CLIMB_STAIR,
        speed_level: 2,
        foot_raise_height_m: 0.01,
        body_height_m: -0.02,
        position_m: [1.25, -2.5],
        euler_rad: [0.1, -0.2, 0.3],
        velocity_m_per_s: [0.4, -0.5],
        yaw_speed_rad_per_s: -0.6,
        led_rgb: [[1, 2, 3], [4, 5, 6], [7, 8, 9], [10, 11, 12]],
        wireless_remote: std::array::from_fn(|i| u8::try_from(i).unwrap_or(0)),
        reserve: 0xCAFE_F00D,
    };
    assert_eq!(HighCmd::decode(&cmd.encode()), Ok(cmd));
}

#[test]
fn bms_bytes_are_always_zero_even_after_decoding_a_battery_off_packet() {
    // A packet asking for battery off (0xA5 at 65) with a valid CRC.
    let mut hostile = design_walk_packet();
    hostile[BMS_OFFSET] = 0xA5;
    seal_packet(&mut hostile, CrcForm::Plain);
    let cmd = HighCmd::decode(&hostile).expect("CRC is valid");
    let packet = cmd.encode();
    assert_ne!(packet[BMS_OFFSET], 0xA5);
    assert_eq!(&packet[BMS_OFFSET..BMS_OFFSET + BMS_LEN], &[0; BMS_LEN]);
    assert_eq!(packet, design_walk_packet());
}

#[test]
fn walk_clamps_to_the_trot_limits() {
    let fast = HighCmd::walk(9.0, -9.0, 99.0, HIGH_LEVEL_FLAG);
    assert_eq!(
        fast,
        HighCmd {
            velocity_m_per_s: [1.5, -1.0],
            yaw_speed_rad_per_s: 4.0,
            ..fast
        }
    );
    let back = HighCmd::walk(-9.0, 9.0, -99.0, HIGH_LEVEL_FLAG);
    assert_eq!(
        back,
        HighCmd {
            velocity_m_per_s: [-1.1, 1.0],
            yaw_speed_rad_per_s: -4.0,
            ..back
        }
    );
}

#[test]
fn walk_maps_non_finite_inputs_to_zero() {
    let cmd = HighCmd::walk(f32::NAN, f32::INFINITY, f32::NEG_INFINITY, HIGH_LEVEL_FLAG);
    assert_eq!(cmd, HighCmd::walk(0.0, 0.0, 0.0, HIGH_LEVEL_FLAG));
    assert_eq!(cmd.mode, Mode::WALK);
}

#[test]
fn limited_zeroes_every_non_finite_float() {
    let cmd = HighCmd {
        foot_raise_height_m: f32::NAN,
        body_height_m: f32::INFINITY,
        position_m: [f32::NAN, 1.0],
        euler_rad: [f32::NEG_INFINITY, 0.5, f32::NAN],
        ..HighCmd::default()
    }
    .limited();
    let expected = HighCmd {
        position_m: [0.0, 1.0],
        euler_rad: [0.0, 0.5, 0.0],
        ..HighCmd::default()
    };
    assert_eq!(cmd, expected);
}

#[test]
fn stand_and_damping_have_zero_velocity() {
    let stand = HighCmd::stand(0x00);
    assert_eq!(
        stand,
        HighCmd {
            level_flag: 0x00,
            ..HighCmd::default()
        }
    );
    assert_eq!(stand.mode, Mode::IDLE);
    assert_eq!(Mode::STAND, Mode::IDLE);
    let damping = HighCmd::damping(HIGH_LEVEL_FLAG);
    assert_eq!(
        damping,
        HighCmd {
            mode: Mode::DAMPING,
            ..HighCmd::default()
        }
    );
    assert_eq!(damping.encode()[22], 7);
}

#[test]
fn wrong_length_is_rejected() {
    for len in [0, 1, 128, 130, 1087] {
        let bytes = vec![0u8; len];
        assert_eq!(
            HighCmd::decode(&bytes),
            Err(Go1Error::WrongLength {
                expected: HIGH_CMD_LEN,
                got: len
            })
        );
    }
}

#[test]
fn bad_head_is_rejected() {
    let mut packet = design_walk_packet();
    packet[1] = 0xEE;
    assert_eq!(
        HighCmd::decode(&packet),
        Err(Go1Error::BadHead { got: [0xFE, 0xEE] })
    );
}

#[test]
fn bad_crc_is_rejected() {
    let mut packet = design_walk_packet();
    packet[53] ^= 0x01; // corrupt the velocity
    let expected = packet_crc(&packet);
    assert_eq!(
        HighCmd::decode(&packet),
        Err(Go1Error::BadCrc {
            expected,
            got: 0x35DD_0A6D
        })
    );
}

#[test]
fn encrypted_crc_is_accepted() {
    let mut packet = design_walk_packet();
    packet[125..].copy_from_slice(&encrypt_crc(0x35DD_0A6D).to_le_bytes());
    assert_eq!(
        HighCmd::decode(&packet),
        Ok(HighCmd::walk(0.3, 0.0, 0.5, HIGH_LEVEL_FLAG))
    );
}

#[test]
fn last_byte_is_outside_the_crc() {
    // 129 / 4 − 1 = 31 words: bytes 124..129 are not covered.
    let mut packet = design_walk_packet();
    packet[124] = 0x77;
    assert_eq!(packet_crc(&packet), 0x35DD_0A6D);
}
