//! Healthy stand-ins pass; each injected fault fails its own check.

use std::process::Command;
use std::time::Duration;

use super::{NAMED, Outcome, StandIns, wait_for_progress};
use crate::hardware::rig::exclusive;

#[test]
fn healthy_stand_ins_pass_every_check() {
    let _one = exclusive();
    let s = StandIns::start(&[], &[]);
    let out = Outcome::of(s.doctor(&["--vacuum", "present"]));
    assert!(out.status.success(), "{:#}\n{}", out.report, out.stderr);
    assert_eq!(out.report["ok"], true, "{:#}", out.report);
    assert!(out.report["first_failed"].is_null());
    for name in NAMED {
        let c = out.check(name);
        assert_eq!(c["ok"], true, "{c}");
        for key in ["value", "limit", "hint"] {
            assert!(c[key].is_string(), "{c}");
        }
    }
    assert!(
        out.check("robot_crc")["value"]
            .as_str()
            .expect("value")
            .contains("encrypted")
    );
}

#[test]
fn corrupted_replies_fail_the_crc_check() {
    let _one = exclusive();
    // One in twenty spoiled: 5 % CRC errors, still 475 good states a second.
    let s = StandIns::start(&["--corrupt-every", "20"], &[]);
    let out = Outcome::of(s.doctor(&[]));
    out.assert_only_failure("robot_crc");
}

#[test]
fn a_silent_robot_fails_the_link_check() {
    let _one = exclusive();
    let s = StandIns::start(&["--silent"], &[]);
    let out = Outcome::of(s.doctor(&[]));
    out.assert_only_failure("robot_link");
    assert_eq!(
        out.named("skipped"),
        ["robot_crc", "robot_rate", "robot_state", "robot_mode"]
    );
}

#[test]
fn a_robot_deaf_to_the_level_flag_fails_the_mode_check_naming_the_flag() {
    let _one = exclusive();
    // Non-EDU firmware: takes only levelFlag 0x00; the doctor sends 0xEE.
    let s = StandIns::start(&["--level-flag", "0x00"], &[]);
    let out = Outcome::of(s.doctor(&[]));
    out.assert_only_failure("robot_mode");
    let hint = out.check("robot_mode")["hint"]
        .as_str()
        .expect("hint")
        .to_owned();
    assert!(hint.contains("--level-flag 0x00"), "{hint}");
    // With the flag it wants, the same robot passes.
    let out = Outcome::of(s.doctor(&["--level-flag", "0x00"]));
    assert_eq!(out.check("robot_mode")["ok"], true, "{:#}", out.report);
}

#[test]
fn a_sensor_at_a_third_of_its_rate_fails_the_rate_check() {
    let _one = exclusive();
    let s = StandIns::start(&[], &["--rate-hz", "3.333"]);
    let out = Outcome::of(s.doctor(&[]));
    out.assert_only_failure("sensor_rate");
}

#[test]
fn a_swapped_chamber_fails_the_bias_check() {
    let _one = exclusive();
    // P1 and P4: their biases differ by 8.5 pressure units at p_v = 300.
    let s = StandIns::start(&[], &["--swap-chambers", "1,4"]);
    let out = Outcome::of(s.doctor(&[]));
    out.assert_only_failure("sensor_bias");
    let hint = out.check("sensor_bias")["hint"]
        .as_str()
        .expect("hint")
        .to_owned();
    assert!(hint.contains("P1 and P4"), "{hint}");
}

#[test]
fn a_missing_calibration_file_fails_the_calibration_check() {
    let _one = exclusive();
    let s = StandIns::start(&[], &[]);
    let missing = crate::support::Scratch::new("doctor-cal").path("no-such-cal.json");
    let out = Outcome::of(s.doctor(&["--calibration", missing.to_str().expect("utf-8")]));
    out.assert_only_failure("calibration");
    assert!(
        out.check("calibration")["value"]
            .as_str()
            .expect("value")
            .contains("no-such-cal.json")
    );
}

/// A stalled host, for real: the whole doctor process is stopped for
/// 300 ms (SIGSTOP, as a hypervisor pause or a suspended laptop stops it)
/// while its control loop runs, then continued. No test-only code path in
/// the product: the loop measures its own lateness.
#[test]
fn a_stalled_loop_fails_the_loop_check() {
    let _one = exclusive();
    let s = StandIns::start(&[], &[]);
    let mut child = s.doctor(&["--loop-seconds", "3"]);
    let stderr = wait_for_progress(&mut child, "host loop");
    // Give the loop time to start, then stop the process.
    std::thread::sleep(Duration::from_millis(1200));
    let pid = child.id().to_string();
    let signal = |sig: &str| {
        let ok = Command::new("kill")
            .args([sig, &pid])
            .status()
            .expect("kill");
        assert!(ok.success(), "kill {sig}");
    };
    signal("-STOP");
    std::thread::sleep(Duration::from_millis(300));
    signal("-CONT");
    let out = child.wait_with_output().expect("doctor ran");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let outcome = Outcome {
        report: serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}")),
        status: out.status,
        stderr: stderr.join().expect("stderr"),
    };
    outcome.assert_only_failure("loop");
    let value = outcome.check("loop")["value"]
        .as_str()
        .expect("value")
        .to_owned();
    assert!(value.contains("worst stall"), "{value}");
}
