//! `tandem serve --backend ros2`: a ROS 2 mobile base as the robot, its
//! driver a CycloneDDS peer with the standard IDL (`tests/dds/ros2_base.py`:
//! Twist in, Odometry out, and no command timeout of its own, so only
//! Tandem's zero Twists stop it). Manual drive and the controller walk
//! it; a stop, a silent base, the e-stop and SIGTERM each end in zero
//! Twists, and the pose Tandem shows is the odometry the driver published.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, sync_channel};
use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serde_json::{Value, json};
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};
use tokio_tungstenite::tungstenite::Message;

use super::dds_python;
use crate::hardware::rig::{f, start_running};
use crate::support::served::{Served, TOKEN, serve_command};
use crate::support::ws::next_json;
use crate::support::{netns, repo};

struct Base {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<Value>,
}

impl Base {
    fn spawn(python: &std::path::Path) -> Self {
        let dir = repo("tests/dds");
        let mut child = Command::new(python)
            .current_dir(&dir)
            .arg(dir.join("ros2_base.py"))
            .args(["--cmd-vel", "rt/base/cmd_vel", "--odom", "rt/base/odom"])
            .args(["--pose", "2.0", "1.0", "0.5"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the base's driver");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, lines) = sync_channel(4096);
        std::thread::Builder::new()
            .name("ros2-base-out".into())
            .spawn(move || {
                for line in BufReader::new(stdout).lines().map_while(Result::ok) {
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
        }
    }

    fn say(&mut self, line: &str) {
        writeln!(self.stdin, "{line}").expect("write");
        self.stdin.flush().expect("flush");
    }

    fn event(&self, kind: &str) -> Value {
        let end = Instant::now() + Duration::from_secs(20);
        while let Some(left) = end.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(v) if v["event"] == kind => return v,
                Ok(_) => {}
                Err(_) => break,
            }
        }
        panic!("the base's driver said no {kind}");
    }

    fn mark(&mut self, name: &str) -> Value {
        self.say(&format!("mark {name}"));
        self.event("marked")["last"].clone()
    }
}

impl Drop for Base {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn moving(t: &Value) -> bool {
    (1..4).any(|i| f(&t[i]) != 0.0)
}

#[test]
fn serve_drives_a_ros2_base_and_every_stop_is_a_zero_twist() {
    if !netns::inside("ros2::base::serve_drives_a_ros2_base_and_every_stop_is_a_zero_twist") {
        return;
    }
    let Some(python) = dds_python() else { return };
    tokio::runtime::Runtime::new()
        .expect("runtime")
        .block_on(drive(&python));
}

#[allow(clippy::too_many_lines)]
async fn drive(python: &std::path::Path) {
    let mut base = Base::spawn(python);
    base.event("ready");
    let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
    let mut cmd = serve_command("127.0.0.1:0");
    cmd.args([
        "--backend",
        "ros2",
        "--cmd-vel",
        "/base/cmd_vel",
        "--odom",
        "/base/odom",
    ])
    .arg("--sensor")
    .arg(cup.slave_path());
    let mut served = Served::spawn(&mut cmd);
    let s = served
        .state_until(Duration::from_secs(20), |s| {
            s["links"]["robot"] == "ok"
                && s["links"]["sensor"] == "ok"
                && s["hardware"]["base"]["states"].as_u64() > Some(20)
        })
        .await;
    assert_eq!(s["backend"], "ros2", "{s}");
    let b = &s["hardware"]["base"];
    assert_eq!(
        (b["cmd_vel"].as_str(), b["odom"].as_str()),
        (Some("/base/cmd_vel"), Some("/base/odom")),
        "{b}"
    );
    for (i, want) in [2.0, 1.0, 0.5].iter().enumerate() {
        assert!((f(&b["pose"][i]) - want).abs() < 1e-9, "pose {i}: {b}");
    }

    // Manual drive walks it.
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
        let m = json!({"vx": 0.25, "vy": 0.0, "wz": 0.2, "seq": seq});
        drive
            .send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let (_, s) = served.api("GET", "/api/state", None).await;
    assert!(f(&s["hardware"]["base"]["velocity"][0]) > 0.1, "{s}");
    drop(drive);
    served
        .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
        .await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    base.mark("driven");

    // The controller on the pushed cup; a silent base halts it.
    assert!(cup.apply(&CupCommand::Pull(10.0)));
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    base.mark("mute");
    base.say("mute");
    let stale = served
        .state_until(Duration::from_secs(2), |s| s["links"]["robot"] == "stale")
        .await;
    base.mark("stale");
    assert_ne!(stale["control"], "running", "{stale}");
    let held = base.mark("held");
    let shown = &stale["hardware"]["base"];
    assert!(
        (f(&shown["pose"][0]) - f(&held["position"][0])).abs() < 1e-9,
        "{shown} vs {held}"
    );
    assert!(
        (f(&shown["pose"][2]) - f(&held["yaw"])).abs() < 1e-9,
        "{shown} vs {held}"
    );
    tokio::time::sleep(Duration::from_millis(150)).await;
    base.mark("stale-held");
    base.say("unmute");
    let (status, reply) = served.api("POST", "/api/control/reset", None).await;
    assert_eq!(status, 200, "{reply}");

    // Again, ended by the e-stop; then SIGTERM.
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    base.mark("before-estop");
    let (status, reply) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!(status, 200, "{reply}");
    tokio::time::sleep(Duration::from_millis(150)).await;
    base.mark("estopped");
    assert!(cup.apply(&CupCommand::Release));
    tokio::time::sleep(Duration::from_millis(300)).await;
    base.mark("sigterm");
    served.sigterm();
    assert!(served.wait_exit(Duration::from_secs(10)).is_some(), "exits");
    base.say("quit");
    let summary = base.event("summary");
    let twists = summary["twists"].as_array().expect("twists");
    let at = |n: &str| usize::try_from(summary["marks"][n].as_u64().expect(n)).expect("fits");
    let seg = |a: &str, b: &str| &twists[at(a)..at(b)];
    let zeros = |s: &[Value]| s.iter().any(|t| !moving(t));
    assert!(
        twists[..at("driven")].iter().any(moving),
        "walked under manual drive"
    );
    assert!(
        seg("driven", "mute").iter().any(moving),
        "walked under the controller"
    );
    assert!(
        zeros(seg("mute", "stale-held")),
        "a zero Twist to the silent base"
    );
    assert!(
        !seg("stale", "stale-held").iter().any(moving),
        "no walk to a silent base"
    );
    assert!(
        seg("stale-held", "before-estop").iter().any(moving),
        "walked after the reset"
    );
    assert!(
        zeros(seg("before-estop", "estopped")),
        "the e-stop's zero Twist"
    );
    assert!(
        !twists[at("estopped")..].iter().any(moving),
        "no walk after the e-stop"
    );
    assert!(zeros(&twists[at("sigterm")..]), "a zero Twist at SIGTERM");
    assert!(!twists.last().is_some_and(moving), "the last Twist is zero");
}
