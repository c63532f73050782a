//! RustDDS's CDR of every message Tandem writes, held byte for byte to
//! CycloneDDS's own serialization of the same values with the standard
//! IDL (`tests/dds/ros2_msgs.py`, run with the project's venv): the proof
//! that a ROS 2 node's rmw reads what Tandem writes.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use rustdds::CDRSerializerAdapter;
use rustdds::no_key::SerializerAdapter;
use serde::Serialize;
use tandem_core::control::{ControlMode, EstopPress, EstopSource, Fault};
use tandem_core::ros2::from_record;
use tandem_core::telemetry::TelemetryRecord;

fn python() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let python = root.join("target/pyenv/bin/python");
    if python.exists() {
        return Some(python);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{} is missing: run scripts/prerequisites.sh",
        python.display()
    );
    eprintln!(
        "\n*** SKIPPED: {} is missing; under CI=true this test fails ***\n",
        python.display()
    );
    None
}

fn rust_cdr<M: Serialize>(m: &M) -> Vec<u8> {
    CDRSerializerAdapter::<M>::to_bytes(m)
        .expect("cdr")
        .to_vec()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn record() -> TelemetryRecord {
    TelemetryRecord {
        seq: 123_456,
        t: 246.912,
        dt: 0.002,
        v: [0.21, -0.07, 0.013],
        u_h: [7.5, -3.25, 0.4],
        f: [10.0, 11.0, 12.5, 9.75],
        robot_pose: [1.25, -0.5, 0.3],
        control: ControlMode::Estopped,
        fault: Some(Fault::SensorStale),
        estop: Some(EstopPress {
            seq: 2,
            source: EstopSource::Ros2,
        }),
        sample_age: Some(0.004),
        state_age: Some(0.0),
        shadow: true,
        ..TelemetryRecord::default()
    }
}

#[test]
fn rustdds_cdr_of_every_message_equals_cyclonedds() {
    let Some(python) = python() else {
        return;
    };
    let r = record();
    let stamp = 1_766_000_000_987_654_321;
    let w = from_record::wrench(&r, stamp);
    let c = from_record::cmd_vel(&r, stamp);
    let tf = from_record::tf(&r, stamp);
    let d = from_record::diagnostics(&r, stamp, "sim");
    let t = from_record::telemetry(&r, stamp);
    let s = tandem_core::ros2::msgs::StringMsg {
        data: "operator pressed".into(),
    };
    let cases: Vec<(&str, serde_json::Value, Vec<u8>)> = vec![
        (
            "WrenchStamped",
            serde_json::to_value(&w).expect("json"),
            rust_cdr(&w),
        ),
        (
            "TwistStamped",
            serde_json::to_value(&c).expect("json"),
            rust_cdr(&c),
        ),
        (
            "TFMessage",
            serde_json::to_value(&tf).expect("json"),
            rust_cdr(&tf),
        ),
        (
            "DiagnosticArray",
            serde_json::to_value(&d).expect("json"),
            rust_cdr(&d),
        ),
        (
            "Telemetry",
            serde_json::to_value(&t).expect("json"),
            rust_cdr(&t),
        ),
        (
            "String",
            serde_json::to_value(&s).expect("json"),
            rust_cdr(&s),
        ),
    ];
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/dds");
    let mut child = Command::new(python)
        .arg(dir.join("ros2_cdr.py"))
        .current_dir(&dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("python");
    {
        let mut stdin = child.stdin.take().expect("stdin");
        for (ty, value, _) in &cases {
            let line = serde_json::json!({"type": ty, "value": value});
            writeln!(stdin, "{line}").expect("write");
        }
    }
    let out = child.wait_with_output().expect("python ran");
    assert!(out.status.success(), "ros2_cdr.py failed");
    let lines: Vec<String> = String::from_utf8(out.stdout)
        .expect("utf-8")
        .lines()
        .map(str::to_owned)
        .collect();
    assert_eq!(lines.len(), cases.len());
    for ((ty, _, rust), cyclone) in cases.iter().zip(&lines) {
        // CycloneDDS's sample begins with the encapsulation header: CDR_LE
        // (00 01) and two option bytes, which RustDDS writes apart.
        assert_eq!(&cyclone[..4], "0001", "{ty}: not CDR_LE");
        assert_eq!(
            &cyclone[8..],
            hex(rust),
            "{ty}: RustDDS and CycloneDDS differ"
        );
    }
}
