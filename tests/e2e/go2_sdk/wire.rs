//! The Go2's messages as Tandem encodes them (RustDDS's CDR, what its
//! writer sends) equal the SDK's own encoding of the same values, byte for
//! byte: a `SportModeState_` with every field set, and a Move request
//! (`tests/dds/sdk_layout.py` holds the values on the SDK's side).

use std::process::Command;

use serde_json::Value;
use tandem_core::go2::sport::{ApiId, move_parameter};
use tandem_core::go2::wire::{
    PathPoint, Request, RequestHeader, RequestIdentity, RequestPolicy, SportModeState,
};
use tandem_server::links::go2::wire_bytes;

use super::{script, sdk2_python};

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

// The SDK's Python floats become f32 on the wire; the same values here,
// computed in f64 as Python does, then cast.
#[allow(clippy::cast_possible_truncation)]
fn f(x: f64) -> f32 {
    x as f32
}

fn the_state() -> SportModeState {
    let mut s = SportModeState::default();
    s.stamp.sec = 1234;
    s.stamp.nanosec = 567_890;
    s.error_code = 7;
    s.imu_state.quaternion = [1.0, 0.25, -0.5, 0.125];
    s.imu_state.gyroscope = [0.5, -0.25, 2.0];
    s.imu_state.accelerometer = [0.01, -0.02, 9.81];
    s.imu_state.rpy = [0.1, -0.2, 0.3];
    s.imu_state.temperature = 41;
    (s.mode, s.progress, s.gait_type) = (3, 0.5, 1);
    s.foot_raise_height = 0.08;
    s.position = [1.25, -0.5, 0.02];
    s.body_height = 0.32;
    s.velocity = [0.3, -0.1, 0.0];
    s.yaw_speed = 0.2;
    s.range_obstacle = [1.0, 2.0, 3.0, 4.0];
    s.foot_force = [120, -5, 300, 42];
    s.foot_position_body = std::array::from_fn(|i| f(0.01 * i as f64));
    s.foot_speed_body = std::array::from_fn(|i| f(-0.02 * i as f64));
    s.path_point = std::array::from_fn(|i| {
        let i = i as f64;
        PathPoint {
            t_from_start: f(0.1 * i),
            x: f(0.2 * i),
            y: f(-0.3 * i),
            yaw: f(0.05 * i),
            vx: 0.5,
            vy: -0.5,
            vyaw: 0.25,
        }
    });
    s
}

#[test]
fn tandems_encoding_is_the_sdks_byte_for_byte() {
    let Some(python) = sdk2_python() else { return };
    let out = Command::new(python)
        .current_dir(script(""))
        .arg(script("sdk_layout.py"))
        .output()
        .expect("run the SDK's layout");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sdk: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let state = wire_bytes(&the_state()).expect("encodes");
    assert_eq!(
        state.len(),
        516,
        "SportModeState_: 4-byte header and 512 of CDR"
    );
    assert_eq!(hex(&state), sdk["state_hex"], "SportModeState_");
    let request = Request {
        header: RequestHeader {
            identity: RequestIdentity {
                id: 987_654_321,
                api_id: ApiId::MOVE.0,
            },
            policy: RequestPolicy {
                priority: 0,
                noreply: true,
            },
            ..RequestHeader::default()
        },
        parameter: move_parameter([0.25, -0.1, 0.5]),
        binary: Vec::new(),
    };
    assert_eq!(
        hex(&wire_bytes(&request).expect("encodes")),
        sdk["move_hex"],
        "a Move request, parameter as the SDK's json.dumps writes it"
    );
}
