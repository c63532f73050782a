//! Tandem as a ROS 2 participant (`tandem serve --ros2`), seen by a
//! CycloneDDS peer with the standard ROS 2 IDL (`tests/dds/ros2_peer.py`,
//! the project's venv): the topics' DDS names, types and reliability, the
//! wrench and the command following the simulated person, and the e-stop
//! topic reaching the loop only with `--ros2-control`. Each test runs in a
//! network namespace of its own (`support::netns`: multicast on `lo`, as
//! RTPS discovery needs), so tests never see one another's participants.

mod base;
mod control;
mod topics;

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, sync_channel};
use std::time::Duration;

use serde_json::Value;

use crate::support::child::Killed;
use crate::support::{python, repo};

/// A person's push the sim plays from the start: the wrench and the
/// command change within the first second.
pub const PUSH: &str = r#"{"scenario": "translate", "start_delay_s": 0.0, "move_time_s": 1.0}"#;

/// The project's Python, checked to import CycloneDDS, or `None` after a
/// loud note (under `CI=true` a missing package fails the test).
pub fn dds_python() -> Option<PathBuf> {
    let python = python()?;
    let imports = Command::new(&python)
        .args(["-c", "import cyclonedds.domain"])
        .output()
        .is_ok_and(|o| o.status.success());
    if imports {
        return Some(python);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "cyclonedds is missing from target/pyenv: run scripts/prerequisites.sh"
    );
    eprintln!(
        "\n*** SKIPPED: cyclonedds is missing from target/pyenv; under CI=true this test fails ***\n"
    );
    None
}

/// The peer, driven one command a line.
pub struct Peer {
    _child: Killed,
    stdin: ChildStdin,
    lines: Receiver<Value>,
}

impl Peer {
    /// Starts the peer on `domain` and waits for it to be ready.
    pub fn start(python: &PathBuf, domain: u16, namespace: &str) -> Self {
        let dir = repo("tests/dds");
        let mut child = Command::new(python)
            .arg(dir.join("ros2_peer.py"))
            .args(["--domain", &domain.to_string(), "--namespace", namespace])
            .current_dir(&dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("ros2_peer.py");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, lines) = sync_channel(16);
        std::thread::Builder::new()
            .name("e2e-ros2-peer".into())
            .spawn(move || {
                for line in BufReader::new(stdout).lines() {
                    let Ok(line) = line else { break };
                    let v: Value = serde_json::from_str(&line).expect("peer JSON");
                    if tx.send(v).is_err() {
                        break;
                    }
                }
            })
            .expect("reader thread");
        let mut peer = Self {
            _child: Killed(child),
            stdin,
            lines,
        };
        let ready = peer.next(Duration::from_secs(20));
        assert_eq!(ready["ready"], true, "{ready}");
        peer
    }

    fn next(&mut self, within: Duration) -> Value {
        self.lines
            .recv_timeout(within)
            .unwrap_or_else(|e| panic!("the peer's answer within {within:?}: {e}"))
    }

    /// Sends one command; its answer.
    pub fn ask(&mut self, command: &str, within: Duration) -> Value {
        writeln!(self.stdin, "{command}").expect("peer stdin");
        self.stdin.flush().expect("flush");
        self.next(within)
    }
}
