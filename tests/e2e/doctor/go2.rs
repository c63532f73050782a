//! `tandem doctor --backend go2` against `tandem fake-go2` on DDS and the
//! stand-in cup, in a network namespace of its own
//! ([`crate::support::netns`]): healthy, every robot check passes; a
//! stand-in that publishes no state fails `robot_link` alone (the rest of
//! the robot's checks skipped), and the exit names it.

use std::process::Stdio;

use super::Outcome;
use crate::support::child::{Killed, first_line};
use crate::support::{netns, tandem};

fn fake_go2(flags: &[&str]) -> Killed {
    let mut go2 = Killed(
        tandem()
            .args(["fake-go2", "--domain", "5"])
            .args(flags)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("fake-go2"),
    );
    let line = first_line(&mut go2.0);
    assert!(line.contains("serving sport"), "{line}");
    go2
}

fn doctor(pty: &str) -> Outcome {
    Outcome::of(
        tandem()
            .args(["doctor", "--json", "--backend", "go2", "--domain", "5"])
            .args(["--loop-seconds", "1", "--sensor", pty])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("doctor"),
    )
}

fn cup() -> (Killed, String) {
    let mut cup = Killed(
        tandem()
            .args(["fake-mighty", "--pty", "--noise", "1.0"])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("fake-mighty"),
    );
    let pty = first_line(&mut cup.0);
    assert!(pty.starts_with("/dev/pts/"), "{pty}");
    (cup, pty)
}

const ROBOT_CHECKS: [&str; 5] = [
    "robot_link",
    "robot_rate",
    "robot_service",
    "robot_state",
    "robot_mode",
];

#[test]
fn the_doctor_passes_a_healthy_go2_and_names_a_silent_one() {
    if !netns::inside("doctor::go2::the_doctor_passes_a_healthy_go2_and_names_a_silent_one") {
        return;
    }
    let (_cup, pty) = cup();
    let robot = fake_go2(&[]);
    let healthy = doctor(&pty);
    for name in ROBOT_CHECKS {
        assert_eq!(healthy.check(name)["status"], "pass", "{}", healthy.report);
    }
    drop(robot);
    let _silent = fake_go2(&["--silent"]);
    let silent = doctor(&pty);
    assert!(!silent.status.success(), "exits non-zero");
    assert_eq!(
        silent.report["first_failed"], "robot_link",
        "{}",
        silent.report
    );
    for name in &ROBOT_CHECKS[1..] {
        assert_eq!(silent.check(name)["status"], "skipped", "{}", silent.report);
    }
    assert!(silent.stderr.contains("robot_link"), "{}", silent.stderr);
}
