//! The three binaries together, as a person runs them on one machine:
//! `tandem fake-go1`, `tandem fake-mighty --pty` and `tandem serve
//! --backend go1`.

use std::io::Write;
use std::process::Stdio;
use std::time::Duration;

use crate::support::child::{Killed, first_line};
use crate::support::served::Served;
use crate::support::{Csv, Scratch, tandem};

use super::rig::{f, serve_go1, start_running};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// The guard serialises whole tests, each on its own runtime: no task of
// this runtime waits for it.
#[allow(clippy::await_holding_lock)]
async fn fake_go1_fake_mighty_and_serve_run_the_whole_path() {
    let _exclusive = super::rig::exclusive();
    let scratch = Scratch::new("hardware-cli");
    let record = scratch.path("cmds.csv");
    let mut robot = Killed(
        tandem()
            .args([
                "fake-go1",
                "--listen",
                "127.0.0.1:0",
                "--corrupt-every",
                "10",
                "--record",
            ])
            .arg(&record)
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
            .args(["fake-mighty", "--pty", "--pull-n", "10"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("fake-mighty"),
    );
    let pty = first_line(&mut cup.0);
    assert!(pty.starts_with("/dev/pts/"), "{pty}");
    let mut served = Served::spawn(&mut serve_go1(
        &robot_addr,
        std::path::Path::new(&pty),
        &["--stand", "zero-walk"],
    ));
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(1000)).await;
    // Commands on stdin reach the cup: a lost vacuum latches detached.
    let stdin = cup.0.stdin.as_mut().expect("stdin");
    writeln!(stdin, "vacuum lost").expect("write");
    tokio::time::sleep(Duration::from_millis(400)).await;
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "detached", "{state}");
    assert!(
        f(&state["hardware"]["robot"]["crc_errors"]) > 0.0,
        "{state}"
    );
    served.sigterm();
    let exited = served
        .wait_exit(Duration::from_secs(10))
        .expect("exits after SIGTERM");
    assert!(exited.success(), "{exited:?}");
    // The stand-in may lag behind on a busy machine: wait until it has
    // written everything the server sent.
    let mut rows = 0;
    for _ in 0..100 {
        tokio::time::sleep(Duration::from_millis(50)).await;
        let now = std::fs::read_to_string(&record)
            .expect("record")
            .lines()
            .count();
        if now == rows {
            break;
        }
        rows = now;
    }
    let csv = Csv::read(&record);
    let vx = csv.column("vx_m_per_s");
    let mode = csv.column("mode");
    assert!(vx.iter().any(|v| *v > 0.2), "the robot was told to walk");
    let last_moving = vx.iter().rposition(|v| *v != 0.0).expect("moved");
    assert!(vx.len() - last_moving > 10, "zero commands at the end");
    // --stand zero-walk: the stop is mode 2 at zero velocity.
    assert!(mode[last_moving + 1..].iter().all(|m| *m == 2.0));
}
