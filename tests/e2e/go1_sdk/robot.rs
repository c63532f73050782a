//! Tandem's Go1 backend against a robot built on Unitree's official SDK
//! (`tests/go1_sdk/sdk_robot.py`: the SDK's server-mode `UDP`, every
//! HighState sealed by the SDK's own CRC code). `tandem serve --backend
//! go1` stands, walks under manual drive and under the controller (the
//! stand-in MIGHTY pushing), and stops by stop, e-stop and SIGTERM, in two
//! set-ups: level flag 0xEE with plain-CRC states to the SDK in developer
//! mode, and level flag 0x00 with encrypted-CRC states to the SDK in its
//! default mode. `/api/state` must show the states as good and decoded to
//! the values the SDK robot wrote; every distinct HighCmd Tandem sent must
//! decode, field by field, to what Tandem meant, and the SDK must encode
//! those fields to the same bytes; spoiled states are counted and ignored,
//! and a silent robot takes the link stale.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, sync_channel};
use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serde_json::{Value, json};
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};
use tokio_tungstenite::tungstenite::Message;

use super::{script, sdk_python};
use crate::hardware::rig::{exclusive, f, serve_go1, start_running};
use crate::support::served::{Served, TOKEN};
use crate::support::ws::next_json;

/// The SDK robot's standing pose (x m, y m, yaw rad), away from zero so a
/// decoding that drops it shows.
const POSE: [f64; 3] = [1.25, -0.5, 0.3];
/// The manual drive's target: forward m/s, sideways m/s, yaw rate rad/s.
const DRIVE: [f32; 3] = [0.25, 0.0, 0.2];
/// Its standing foot forces and battery (tests/go1_sdk/sdk_robot.py).
const STANDING_FEET: [i64; 4] = [142, 151, 147, 139];
const BATTERY_PERCENT: u64 = 87;

/// The Python robot: its stdin for commands, its JSON lines as they come.
struct SdkRobot {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<Value>,
    port: u16,
}

impl SdkRobot {
    fn spawn(python: &std::path::Path, crc: &str, developer: bool) -> Self {
        let port = std::net::UdpSocket::bind("127.0.0.1:0")
            .and_then(|s| s.local_addr())
            .expect("free port")
            .port();
        let mut cmd = Command::new(python);
        cmd.arg(script("sdk_robot.py"))
            .args(["--port", &port.to_string(), "--crc", crc])
            .args(["--pose", "1.25", "-0.5", "0.3"]);
        if developer {
            cmd.arg("--developer");
        }
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn the SDK robot");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, lines) = sync_channel(4096);
        std::thread::Builder::new()
            .name("sdk-robot-out".into())
            .spawn(move || {
                for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                    // The SDK prints its own lines ("UDP Initialized…").
                    if let Ok(v) = serde_json::from_str::<Value>(&line) {
                        let _ = tx.send(v);
                    }
                }
            })
            .expect("reader thread");
        Self {
            child,
            stdin,
            lines,
            port,
        }
    }

    fn say(&mut self, line: &str) {
        writeln!(self.stdin, "{line}").expect("write to the SDK robot");
        self.stdin.flush().expect("flush");
    }

    /// Notes in the robot's sequence how many commands it has taken now,
    /// once it has read the line.
    fn mark(&mut self, name: &str) {
        self.say(&format!("mark {name}"));
        let end = Instant::now() + Duration::from_secs(5);
        loop {
            let v = self.event("stdin", Duration::from_secs(5));
            if v["line"] == format!("mark {name}") {
                return;
            }
            assert!(Instant::now() < end, "mark {name} not read");
        }
    }

    fn event(&self, kind: &str, within: Duration) -> Value {
        let end = Instant::now() + within;
        while let Some(left) = end.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(v) if v["event"] == kind => return v,
                Ok(_) => {}
                Err(_) => break,
            }
        }
        panic!("the SDK robot said no {kind} within {within:?}");
    }

    fn quit(mut self) -> Value {
        self.say("quit");
        let summary = self.event("summary", Duration::from_secs(30));
        let _ = self.child.wait();
        summary
    }
}

impl Drop for SdkRobot {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

async fn robot_report(served: &Served) -> Value {
    let (_, state) = served.api("GET", "/api/state", None).await;
    state["hardware"]["robot"].clone()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-6
}

fn moving(c: &Value) -> bool {
    c[0] == 2 && (1..4).any(|i| f(&c[i]) != 0.0)
}

/// The whole drive: stand, manual walk, controller walk, stop, e-stop,
/// spoiled and missing states, SIGTERM; then what the SDK robot saw.
// The rig lock is held across awaits on purpose: each test has its own
// runtime, and the lock only keeps the rigs from running at once.
#[allow(clippy::await_holding_lock)]
async fn drive_the_sdk_robot(crc: &str, developer: bool, level_flag: u8) {
    let Some(python) = sdk_python() else { return };
    let _exclusive = exclusive();
    let mut robot = SdkRobot::spawn(&python, crc, developer);
    let layout = robot.event("ready", Duration::from_secs(20))["layout"].clone();
    assert_eq!(
        layout["recv"], 0,
        "the SDK's client took the robot's state: {layout}"
    );
    assert_eq!(layout["soc"], BATTERY_PERCENT, "{layout}");
    assert!(close(f(&layout["rpy"][2]), POSE[2]), "{layout}");

    let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
    let level = format!("0x{level_flag:02X}");
    let mut served = Served::spawn(&mut serve_go1(
        &format!("127.0.0.1:{}", robot.port),
        cup.slave_path(),
        &["--level-flag", &level],
    ));

    // Standing: the SDK's states are good and decode to what it wrote.
    let s = served
        .state_until(Duration::from_secs(10), |s| {
            s["links"]["robot"] == "ok"
                && s["links"]["sensor"] == "ok"
                && s["hardware"]["robot"]["good"].as_u64() > Some(50)
        })
        .await;
    let r = &s["hardware"]["robot"];
    for counter in ["crc_errors", "bad_length", "bad_head", "foreign"] {
        assert_eq!(r[counter], 0, "{counter}: {r}");
    }
    assert_eq!(r["crc_form"], crc, "{r}");
    assert_eq!(r["mode"], 0, "standing: {r}");
    for (i, want) in POSE.iter().enumerate() {
        assert!(close(f(&r["pose"][i]), *want), "pose {i}: {r}");
    }
    assert!(close(f(&r["body_height_m"]), 0.28), "{r}");
    assert_eq!(r["battery_percent"], BATTERY_PERCENT, "{r}");
    assert_eq!(r["foot_force"], json!(STANDING_FEET), "{r}");
    assert_eq!(r["foot_contact"], json!([true, true, true, true]), "{r}");

    // Manual drive: the deadman walks it forward; the SDK's odometry shows.
    let url = format!("ws://{}/ws/drive?token={TOKEN}", served.addr);
    let (mut drive, _) = tokio_tungstenite::connect_async(url).await.expect("drive");
    assert_eq!(next_json(&mut drive).await.expect("hello")["type"], "hello");
    let (status, reply) = served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 200, "{reply}");
    let until = Instant::now() + Duration::from_millis(800);
    for seq in 1.. {
        if Instant::now() > until {
            break;
        }
        let m = json!({"vx": DRIVE[0], "vy": DRIVE[1], "wz": DRIVE[2], "seq": seq});
        drive
            .send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let walking = robot_report(&served).await;
    assert_eq!(walking["mode"], 2, "walking: {walking}");
    assert_eq!(walking["gait"], 1, "a trot: {walking}");
    assert!(f(&walking["velocity"][0]) > 0.1, "{walking}");
    assert!(
        f(&walking["pose"][0]) > POSE[0] + 0.02,
        "it moved: {walking}"
    );
    drop(drive);
    served
        .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
        .await;

    robot.mark("driven");

    // The controller, the cup pushed: it walks; a stop ramps to zero and
    // only zeros follow.
    assert!(cup.apply(&CupCommand::Pull(10.0)));
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(600)).await;
    let (status, reply) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{reply}");
    served
        .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
        .await;
    // The stop ramp (2 m/s², from at most 1 m/s) is over within 0.5 s.
    tokio::time::sleep(Duration::from_millis(700)).await;
    robot.mark("rest");
    tokio::time::sleep(Duration::from_millis(300)).await;
    robot.mark("restart");

    // Again, ended by the e-stop: zero from the next tick on.
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    let (status, reply) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!(status, 200, "{reply}");
    // Commands already on their way have landed by then.
    tokio::time::sleep(Duration::from_millis(100)).await;
    robot.mark("estopped");
    assert!(cup.apply(&CupCommand::Release));

    // Spoiled states: counted by kind, ignored; the link stays up.
    let before = robot_report(&served).await;
    for kind in ["crc", "short", "head"] {
        robot.say(kind);
        robot.event("injected", Duration::from_secs(5));
    }
    tokio::time::sleep(Duration::from_millis(100)).await;
    let after = robot_report(&served).await;
    for (counter, n) in [("crc_errors", 1), ("bad_length", 1), ("bad_head", 1)] {
        let grew = after[counter].as_u64().unwrap_or(0) - before[counter].as_u64().unwrap_or(0);
        assert_eq!(grew, n, "{counter}: before {before}, after {after}");
    }
    assert!(after["good"].as_u64() > before["good"].as_u64(), "{after}");

    // A silent robot: the link goes stale (100 ms, docs/hardware.md).
    robot.say("mute");
    let muted = Instant::now();
    served
        .state_until(Duration::from_secs(2), |s| s["links"]["robot"] == "stale")
        .await;
    eprintln!("SDK robot muted: link stale after {:?}", muted.elapsed());
    robot.say("unmute");
    served
        .state_until(Duration::from_secs(3), |s| s["links"]["robot"] == "ok")
        .await;

    // SIGTERM: the server's last packets are zero commands.
    served.sigterm();
    assert!(served.wait_exit(Duration::from_secs(10)).is_some(), "exits");
    let summary = robot.quit();
    check_summary(&summary, level_flag);
}

/// What the SDK robot saw: every command accepted by the SDK, the stops
/// held, and every distinct command as Tandem meant it and as the SDK
/// encodes it. The SDK's server reads the newest command of those waiting,
/// as a robot does, so the sequence has gaps; the driver's moments are
/// placed in it by the robot's own marks.
fn check_summary(summary: &Value, level_flag: u8) {
    let codes = &summary["recv_codes"];
    let seq = summary["sequence"].as_array().expect("sequence");
    let mark = |name: &str| {
        let at = summary["marks"][name].as_u64();
        usize::try_from(at.unwrap_or_else(|| panic!("no mark {name}"))).expect("fits")
    };
    let (driven, rest, restart, estopped) = (
        mark("driven"),
        mark("rest"),
        mark("restart"),
        mark("estopped"),
    );
    assert_eq!(summary["unreadable"], 0, "{codes}");
    assert!(
        codes.get("-3").is_none(),
        "the SDK refused a command's CRC: {codes}"
    );
    assert_eq!(codes["0"].as_u64(), Some(seq.len() as u64), "{codes}");
    assert!(seq.len() > 1000, "{} commands", seq.len());
    let moving_ix: Vec<usize> = (0..seq.len()).filter(|&i| moving(&seq[i])).collect();
    assert!(
        moving_ix.iter().any(|&i| i < driven),
        "it walked under manual drive"
    );
    assert!(
        moving_ix.iter().any(|&i| (driven..rest).contains(&i)),
        "it walked under the controller"
    );
    assert!(
        moving_ix.iter().any(|&i| (restart..estopped).contains(&i)),
        "it walked again after the restart"
    );
    assert!(
        !moving_ix.iter().any(|i| (rest..restart).contains(i)),
        "a moving command after the stop's ramp ({rest}..{restart})"
    );
    let last_moving = moving_ix.last().copied().unwrap_or(0);
    assert!(
        last_moving < estopped,
        "a moving command after the e-stop ({last_moving} ≥ {estopped})"
    );
    let tail = seq.len() - last_moving - 1;
    assert!(
        tail > 50,
        "zeros after the last moving command, SIGTERM's among them: {tail}"
    );
    assert!(
        !moving(seq.last().expect("a last")),
        "the last packet stands"
    );

    let distinct = summary["distinct"].as_array().expect("distinct");
    let identical = distinct.iter().filter(|d| d["identical"] == true).count();
    eprintln!(
        "SDK robot (level 0x{level_flag:02X}): {} commands accepted by the SDK, {} states sent, \
         {} distinct commands, {identical} re-encoded byte-identical by the SDK; Recv codes {codes}",
        seq.len(),
        summary["states_sent"],
        distinct.len(),
    );
    assert_eq!(
        identical,
        distinct.len(),
        "the SDK encodes Tandem's fields to Tandem's bytes"
    );
    let mut walks = 0;
    for d in distinct {
        let c = &d["fields"];
        assert_eq!(c["levelFlag"], level_flag, "{d}");
        assert_eq!(c["bms_off"], 0, "never the battery switch: {d}");
        assert_eq!(c["nonzero_tail"], false, "{d}");
        for k in ["speedLevel", "footRaiseHeight", "bodyHeight"] {
            assert!(f(&c[k]).abs() < f64::MIN_POSITIVE, "{k}: {d}");
        }
        assert_eq!(c["euler"], json!([0.0, 0.0, 0.0]), "{d}");
        match c["mode"].as_u64() {
            Some(0) => assert!(f(&c["velocity0"]) == 0.0 && f(&c["yawSpeed"]) == 0.0, "{d}"),
            Some(2) => {
                walks += 1;
                assert_eq!(c["gaitType"], 1, "walks trot: {d}");
                assert!(
                    f(&c["velocity0"]).abs() <= 1.0 && f(&c["velocity1"]).abs() <= 1.0,
                    "{d}"
                );
                assert!(f(&c["yawSpeed"]).abs() <= 3.52, "{d}");
            }
            _ => panic!("a mode Tandem never sends: {d}"),
        }
    }
    assert!(walks > 20, "{walks} distinct walk commands");
    // The manual drive's target, held once the ramp reached it, arrives
    // as Tandem meant it, to the f32.
    let target = distinct.iter().any(|d| {
        let c = &d["fields"];
        c["mode"] == 2
            && f(&c["velocity0"]).to_bits() == f64::from(DRIVE[0]).to_bits()
            && f(&c["velocity1"]).to_bits() == f64::from(DRIVE[1]).to_bits()
            && f(&c["yawSpeed"]).to_bits() == f64::from(DRIVE[2]).to_bits()
    });
    assert!(target, "no command at the drive's target {DRIVE:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tandem_drives_an_sdk_robot_with_plain_crc_in_developer_mode() {
    drive_the_sdk_robot("plain", true, 0xEE).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tandem_drives_an_sdk_robot_with_encrypted_crc_and_level_flag_0x00() {
    drive_the_sdk_robot("encrypted", false, 0x00).await;
}
