//! `tandem doctor` end to end: the real binary against the real stand-ins
//! (`tandem fake-go1` over loopback UDP, `tandem fake-mighty --pty`). On
//! healthy stand-ins every check passes; each fault the stand-ins (or the
//! doctor's own input, or the host) can inject makes exactly its check
//! fail, named in the JSON and in the exit, and no other check fail
//! (checks that could not be measured are `skipped`, naming the cause).

mod faults;
mod gate;
mod go2;
mod sign_check;

use std::io::{BufRead, BufReader};
use std::process::{Child, ExitStatus, Stdio};
use std::time::Duration;

use serde_json::Value;

use crate::support::child::{Killed, first_line};
use crate::support::tandem;

/// The two stand-ins, started with extra flags.
pub(crate) struct StandIns {
    pub robot_addr: String,
    pub pty: String,
    _robot: Killed,
    _cup: Killed,
    /// A doctor run measures rates and the loop's lateness: it takes the
    /// heavy tests' turn, so neither it nor they are judged on each
    /// other's load. Dropped last, after the stand-ins are killed.
    _turn: std::sync::MutexGuard<'static, ()>,
}

impl StandIns {
    pub fn start(robot_flags: &[&str], cup_flags: &[&str]) -> Self {
        let turn = crate::support::heavy();
        let mut robot = Killed(
            tandem()
                .args(["fake-go1", "--listen", "127.0.0.1:0"])
                .args(robot_flags)
                .stdout(Stdio::piped())
                .stderr(Stdio::null())
                .spawn()
                .expect("fake-go1"),
        );
        let robot_addr = first_line(&mut robot.0)
            .strip_prefix("fake-go1 listening on ")
            .expect("address line")
            .to_owned();
        let mut cup = Killed(
            tandem()
                .args(["fake-mighty", "--pty", "--noise", "1.0"])
                .args(cup_flags)
                .stdin(Stdio::null())
                .stdout(Stdio::piped())
                .stderr(Stdio::null())
                .spawn()
                .expect("fake-mighty"),
        );
        let pty = first_line(&mut cup.0);
        assert!(pty.starts_with("/dev/pts/"), "{pty}");
        Self {
            robot_addr,
            pty,
            _robot: robot,
            _cup: cup,
            _turn: turn,
        }
    }

    /// `tandem doctor --json` against these stand-ins, with `extra` flags
    /// (the loop runs 2 s unless they say otherwise).
    pub fn doctor(&self, extra: &[&str]) -> Child {
        let loop_seconds: &[&str] = if extra.contains(&"--loop-seconds") {
            &[]
        } else {
            &["--loop-seconds", "2"]
        };
        tandem()
            .args(["doctor", "--json", "--local-port", "0"])
            .args(loop_seconds)
            .args(["--robot", &self.robot_addr, "--sensor", &self.pty])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("doctor")
    }
}

/// A finished doctor: its JSON, its exit and its stderr.
pub(crate) struct Outcome {
    pub report: Value,
    pub status: ExitStatus,
    pub stderr: String,
}

impl Outcome {
    pub fn of(child: Child) -> Self {
        let out = child.wait_with_output().expect("doctor ran");
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let report: Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("doctor's JSON ({e}): {text}\nstderr: {stderr}"));
        Self {
            report,
            status: out.status,
            stderr,
        }
    }

    /// The names of the checks with `status`.
    pub fn named(&self, status: &str) -> Vec<String> {
        self.report["checks"]
            .as_array()
            .expect("checks")
            .iter()
            .filter(|c| c["status"] == status)
            .map(|c| c["name"].as_str().expect("name").to_owned())
            .collect()
    }

    pub fn check(&self, name: &str) -> &Value {
        self.report["checks"]
            .as_array()
            .expect("checks")
            .iter()
            .find(|c| c["name"] == name)
            .unwrap_or_else(|| panic!("no check {name}: {}", self.report))
    }

    /// Exactly `name` failed, first, with a hint, and the exit names it;
    /// every other check passed or was skipped because of it. The host's
    /// `loop` is the one exception for faults of the stand-ins: it measures
    /// this machine, which parallel tests and other builds load, and it is
    /// the last check, so it can never be the first failure there; the
    /// healthy run and the stalled loop's own test hold it strictly.
    pub fn assert_only_failure(&self, name: &str) {
        let all = &self.report;
        let mut failed = self.named("fail");
        if name != "loop" {
            failed.retain(|n| n != "loop");
        }
        assert_eq!(failed, [name], "{all:#}");
        assert_eq!(all["ok"], false, "{all:#}");
        assert_eq!(all["first_failed"], name, "{all:#}");
        assert!(!self.status.success(), "{:?}", self.status);
        assert!(
            self.stderr.contains(&format!("`{name}`")),
            "{}",
            self.stderr
        );
        let failed = self.check(name);
        assert_eq!(failed["ok"], false);
        assert!(
            !failed["hint"].as_str().expect("hint").is_empty(),
            "{failed}"
        );
        for skipped in self.named("skipped") {
            let hint = self.check(&skipped)["hint"]
                .as_str()
                .expect("hint")
                .to_owned();
            assert!(hint.contains(&format!("`{name}`")), "{skipped}: {hint}");
        }
    }
}

/// Every check the pre-flight must report.
pub(crate) const NAMED: [&str; 9] = [
    "robot_link",
    "robot_crc",
    "robot_rate",
    "sensor_port",
    "sensor_rate",
    "sensor_parse",
    "sensor_plausible",
    "calibration",
    "loop",
];

/// Waits for the doctor's stderr to say `what`, passing the rest on.
pub(crate) fn wait_for_progress(child: &mut Child, what: &str) -> std::thread::JoinHandle<String> {
    let stderr = child.stderr.take().expect("stderr");
    let (tx, rx) = std::sync::mpsc::sync_channel(1);
    let what = what.to_owned();
    let reader = std::thread::Builder::new()
        .name("doctor-stderr".into())
        .spawn(move || {
            let mut all = String::new();
            let mut told = false;
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if !told && line.contains(&what) {
                    let _ = tx.send(());
                    told = true;
                }
                all += &line;
                all.push('\n');
            }
            all
        })
        .expect("stderr reader");
    rx.recv_timeout(Duration::from_secs(30))
        .expect("progress line");
    reader
}
