use super::*;
use crate::go1::{encrypt_crc, packet_crc};

/// A hand-built packet: a walking robot at (1, 2) with yaw 0.5 rad.
fn golden_packet(crc_le: [u8; 4]) -> [u8; HIGH_STATE_LEN] {
    let mut p = [0u8; HIGH_STATE_LEN];
    p[0..3].copy_from_slice(&[0xFE, 0xEF, 0xEE]);
    p[22..26].copy_from_slice(&[0x00, 0x00, 0x80, 0x3F]); // quaternion w = 1.0
    p[70..74].copy_from_slice(&[0x00, 0x00, 0x00, 0x3F]); // rpy yaw = 0.5
    p[838] = 100; // bms SOC
    p[869..871].copy_from_slice(&[0x2C, 0x01]); // footForce[0] = 300
    p[885] = 2; // mode: walk
    p[890] = 1; // gaitType: trot
    p[895..899].copy_from_slice(&[0x00, 0x00, 0x80, 0x3F]); // position x = 1.0
    p[899..903].copy_from_slice(&[0x00, 0x00, 0x00, 0x40]); // position y = 2.0
    p[907..911].copy_from_slice(&[0x00, 0x00, 0x80, 0x3E]); // bodyHeight = 0.25
    p[911..915].copy_from_slice(&[0x00, 0x00, 0x00, 0x3F]); // velocity x = 0.5
    p[923..927].copy_from_slice(&[0x00, 0x00, 0x00, 0xBF]); // yawSpeed = -0.5
    p[1039] = 0x55; // wirelessRemote[0]
    p[1079..1083].copy_from_slice(&[0xDD, 0xCC, 0xBB, 0xAA]); // reserve
    p[1083..1087].copy_from_slice(&crc_le);
    p
}

const GOLDEN_PLAIN_CRC: [u8; 4] = [0xD3, 0x18, 0x81, 0xB2]; // 0xB28118D3
const GOLDEN_ENCRYPTED_CRC: [u8; 4] = [0xA1, 0x4B, 0x5F, 0x0D]; // 0x0D5F4BA1

fn golden_state() -> HighState {
    let mut state = HighState::default();
    state.imu.quaternion_wxyz = [1.0, 0.0, 0.0, 0.0];
    state.imu.rpy_rad = [0.0, 0.0, 0.5];
    state.bms.soc_percent = 100;
    state.foot_force = [300, 0, 0, 0];
    state.mode = Mode::WALK;
    state.gait = Gait::TROT;
    state.position_m = [1.0, 2.0, 0.0];
    state.body_height_m = 0.25;
    state.velocity_m_per_s = [0.5, 0.0, 0.0];
    state.yaw_speed_rad_per_s = -0.5;
    state.wireless_remote[0] = 0x55;
    state.reserve = 0xAABB_CCDD;
    state
}

#[test]
fn encodes_to_golden_bytes_in_both_crc_forms() {
    assert_eq!(
        golden_state().encode(CrcForm::Plain),
        golden_packet(GOLDEN_PLAIN_CRC)
    );
    assert_eq!(
        golden_state().encode(CrcForm::Encrypted),
        golden_packet(GOLDEN_ENCRYPTED_CRC)
    );
}

#[test]
fn golden_crc_forms_agree_with_the_crc_functions() {
    let plain = u32::from_le_bytes(GOLDEN_PLAIN_CRC);
    assert_eq!(packet_crc(&golden_packet([0; 4])), plain);
    assert_eq!(encrypt_crc(plain), u32::from_le_bytes(GOLDEN_ENCRYPTED_CRC));
}

#[test]
fn decodes_golden_bytes_in_both_crc_forms() {
    let plain = HighState::decode_with_crc_form(&golden_packet(GOLDEN_PLAIN_CRC));
    assert_eq!(plain, Ok((golden_state(), CrcForm::Plain)));
    let encrypted = HighState::decode_with_crc_form(&golden_packet(GOLDEN_ENCRYPTED_CRC));
    assert_eq!(encrypted, Ok((golden_state(), CrcForm::Encrypted)));
    assert_eq!(
        HighState::decode(&golden_packet(GOLDEN_ENCRYPTED_CRC)),
        Ok(golden_state())
    );
}

#[test]
fn every_part_roundtrips() {
    let mut state = golden_state();
    state.serial_number = [1, 2];
    state.version = [3, 4];
    state.band_width = 0x0506;
    state.imu.gyroscope_rad_per_s = [0.1, 0.2, 0.3];
    state.imu.accelerometer_m_per_s2 = [0.0, 0.0, 9.81];
    state.imu.temperature_c = -5;
    state.motor_state[0].q_rad = 0.7;
    state.motor_state[11].tau_est_nm = -3.5;
    state.motor_state[19].reserve = [9, 10];
    state.motor_state[19].temperature_c = 40;
    state.bms.current_ma = -1234;
    state.bms.cell_voltage_mv[9] = 3900;
    state.bms.bq_ntc_c = [25, 26];
    state.bms.mcu_ntc_c = [30, 31];
    state.foot_force_est = [-1, 2, -3, 4];
    state.progress = 0.5;
    state.foot_raise_height_m = 0.08;
    state.range_obstacle_m = [1.0, 2.0, 3.0, 4.0];
    state.foot_position_m[3] = [0.2, -0.1, -0.3];
    state.foot_speed_m_per_s[0] = [0.01, 0.02, 0.03];
    state.wireless_remote[39] = 0xAA;
    for form in [CrcForm::Plain, CrcForm::Encrypted] {
        assert_eq!(
            HighState::decode_with_crc_form(&state.encode(form)),
            Ok((state, form))
        );
    }
}

#[test]
fn motor_and_foot_fields_sit_at_their_offsets() {
    let mut state = HighState::default();
    state.motor_state[1].q_rad = 1.0;
    state.foot_position_m[0][0] = 2.0;
    state.foot_speed_m_per_s[3][2] = -2.0;
    let p = state.encode(CrcForm::Plain);
    // Motor 1 starts at 75 + 38; its q follows the mode byte.
    assert_eq!(&p[114..118], &1.0f32.to_le_bytes());
    assert_eq!(&p[943..947], &2.0f32.to_le_bytes());
    assert_eq!(&p[1035..1039], &(-2.0f32).to_le_bytes());
}

#[test]
fn wrong_length_is_rejected() {
    for len in [0, 129, 1086, 1088, 2000] {
        let bytes = vec![0u8; len];
        assert_eq!(
            HighState::decode(&bytes),
            Err(Go1Error::WrongLength {
                expected: HIGH_STATE_LEN,
                got: len
            })
        );
    }
}

#[test]
fn bad_head_is_rejected() {
    let mut packet = golden_packet(GOLDEN_PLAIN_CRC);
    packet[0] = 0x00;
    assert_eq!(
        HighState::decode(&packet),
        Err(Go1Error::BadHead { got: [0x00, 0xEF] })
    );
}

#[test]
fn bad_crc_is_rejected() {
    let mut packet = golden_packet(GOLDEN_PLAIN_CRC);
    packet[885] = 0; // mode changed in flight
    let expected = packet_crc(&packet);
    let got = u32::from_le_bytes(GOLDEN_PLAIN_CRC);
    assert_eq!(
        HighState::decode(&packet),
        Err(Go1Error::BadCrc { expected, got })
    );
}

#[test]
fn bytes_after_the_covered_words_do_not_change_the_crc() {
    // 1087 / 4 − 1 = 270 words: bytes 1080..1083 of `reserve` are uncovered.
    let mut packet = golden_packet([0; 4]);
    packet[1080..1083].copy_from_slice(&[1, 2, 3]);
    assert_eq!(packet_crc(&packet), u32::from_le_bytes(GOLDEN_PLAIN_CRC));
}

#[test]
fn a_foot_is_on_the_ground_above_the_contact_threshold() {
    let at = FOOT_CONTACT_MIN_RAW;
    assert_eq!(
        foot_contact([at + 1, at, 0, -5]),
        [true, false, false, false],
        "above the threshold only; a negative (unloaded, offset) reading is in the air"
    );
    assert_eq!(foot_contact([300, 150, 140, 135]), [true; 4]);
}
