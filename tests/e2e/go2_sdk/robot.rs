//! Tandem's Go2 backend against a Go2 built on Unitree's official SDK2
//! (`tests/dds/sdk_go2.py`: the SDK's rpc `Server` named `sport` and its
//! channel publisher of `SportModeState_`, decoding every request with
//! the SDK's own IDL). `tandem serve --backend go2` stands, walks under
//! manual drive and under the controller (the stand-in MIGHTY pushing),
//! and stops by stop, a stale robot, a lost vacuum, e-stop, SIGTERM and
//! a panic; each stop path ends in StopMove. `/api/state` must show the state the SDK published.

use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serde_json::{Value, json};
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};
use tokio_tungstenite::tungstenite::Message;

use super::sdk_go2::SdkGo2;
use super::sdk2_python;
use crate::hardware::rig::{f, start_running};
use crate::support::netns;
use crate::support::served::{Served, TOKEN, serve_command};
use crate::support::ws::next_json;

/// The SDK robot's starting pose (x m, y m, yaw rad), away from zero.
const POSE: [f64; 3] = [1.25, -0.5, 0.3];

async fn go2_report(served: &Served) -> Value {
    let (_, state) = served.api("GET", "/api/state", None).await;
    state["hardware"]["go2"].clone()
}

/// f32 on the wire: equal to the f32 the SDK wrote.
fn same(a: &Value, b: &Value) -> bool {
    (f(a) - f(b)).abs() < 1e-6
}

#[test]
fn serve_drives_the_sdks_go2_and_every_stop_is_stop_move() {
    if !netns::inside("go2_sdk::robot::serve_drives_the_sdks_go2_and_every_stop_is_stop_move") {
        return;
    }
    let Some(python) = sdk2_python() else { return };
    tokio::runtime::Runtime::new()
        .expect("runtime")
        .block_on(drive(&python));
}

#[allow(clippy::too_many_lines)]
async fn drive(python: &std::path::Path) {
    let mut robot = SdkGo2::spawn(python);
    robot.event("ready", Duration::from_secs(30));
    let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
    let mut cmd = serve_command("127.0.0.1:0");
    cmd.args(["--backend", "go2", "--sensor"])
        .arg(cup.slave_path());
    let mut served = Served::spawn(&mut cmd);

    // Standing: the SDK's states arrive and decode to what it wrote.
    let s = served
        .state_until(Duration::from_secs(20), |s| {
            s["links"]["robot"] == "ok"
                && s["links"]["sensor"] == "ok"
                && s["hardware"]["go2"]["states"].as_u64() > Some(50)
                && s["hardware"]["go2"]["api_version_ok"] == true
        })
        .await;
    let g = &s["hardware"]["go2"];
    assert_eq!(
        (g["foreign"].as_u64(), g["repeated"].as_u64()),
        (Some(0), Some(0)),
        "{g}"
    );
    // Balance stand, or locomotion at zero after the stop's zero Moves.
    assert!(g["mode"] == 1 || g["mode"] == 3, "standing: {g}");
    assert_eq!(g["velocity"], json!([0.0, 0.0, 0.0]), "still: {g}");
    for (i, want) in POSE.iter().enumerate() {
        assert!((f(&g["pose"][i]) - want).abs() < 1e-6, "pose {i}: {g}");
    }
    assert_eq!(g["last_reply_code"], 0, "{g}");

    // A live Start is held on the pre-flight, as on the Go1; the robot's
    // checks pass against the SDK's Go2.
    let (status, body) = served.api_text("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "{body}");
    assert!(body.contains("pre-flight"), "{body}");
    let (status, pf) = served.api("GET", "/api/preflight", None).await;
    assert_eq!(status, 200, "{pf}");
    let checks = pf["report"]["checks"].as_array().expect("checks");
    for name in [
        "robot_link",
        "robot_rate",
        "robot_service",
        "robot_state",
        "robot_mode",
    ] {
        let c = checks.iter().find(|c| c["name"] == name).expect(name);
        assert_eq!(c["ok"], true, "{c}");
    }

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
        let m = json!({"vx": 0.25, "vy": 0.0, "wz": 0.2, "seq": seq});
        drive
            .send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let walking = go2_report(&served).await;
    assert_eq!(walking["mode"], 3, "locomotion: {walking}");
    assert!(f(&walking["velocity"][0]) > 0.1, "{walking}");
    assert!(
        f(&walking["pose"][0]) > POSE[0] + 0.02,
        "it moved: {walking}"
    );
    drop(drive);
    served
        .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
        .await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    robot.mark("driven");

    // The controller, the cup pushed: it walks; a stop ramps to zero.
    assert!(cup.apply(&CupCommand::Pull(10.0)));
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(600)).await;
    let (status, reply) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{reply}");
    served
        .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
        .await;
    tokio::time::sleep(Duration::from_millis(700)).await;
    robot.mark("rest");
    tokio::time::sleep(Duration::from_millis(300)).await;
    robot.mark("restart");

    // A robot gone silent while walking: stale within 100 ms, a halt.
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    robot.mark("mute");
    robot.say("mute");
    tokio::time::sleep(Duration::from_millis(20)).await;
    let held = robot.mark("muted");
    let stale = served
        .state_until(Duration::from_secs(2), |s| s["links"]["robot"] == "stale")
        .await;
    robot.mark("stale");
    assert_ne!(
        stale["control"], "running",
        "a stale robot halts the loop: {stale}"
    );
    // What Tandem holds is the last state the SDK published.
    let shown = &stale["hardware"]["go2"];
    assert_eq!(shown["mode"], held["mode"], "{shown} vs {held}");
    for (i, key) in [(0, "position"), (1, "position")] {
        assert!(
            same(&shown["pose"][i], &held[key][i]),
            "{key}[{i}]: {shown} vs {held}"
        );
    }
    assert!(same(&shown["pose"][2], &held["yaw"]), "{shown} vs {held}");
    assert!(
        same(&shown["velocity"][0], &held["velocity"][0]),
        "{shown} vs {held}"
    );
    assert!(
        same(&shown["velocity"][2], &held["yaw_speed"]),
        "{shown} vs {held}"
    );
    tokio::time::sleep(Duration::from_millis(100)).await;
    robot.mark("stale-held");
    robot.say("unmute");
    let (status, reply) = served.api("POST", "/api/control/reset", None).await;
    assert_eq!(status, 200, "reset after the fault: {reply}");

    // The vacuum lost while walking: detached, latched, StopMove.
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    robot.mark("before-vacuum");
    assert!(cup.apply(&CupCommand::VacuumLost(true)));
    let off = served
        .state_until(Duration::from_secs(3), |s| s["control"] == "detached")
        .await;
    assert_eq!(off["hardware"]["sensor"]["vacuum_lost"], true, "{off}");
    robot.mark("detached");
    tokio::time::sleep(Duration::from_millis(100)).await;
    robot.mark("detached-held");
    assert!(cup.apply(&CupCommand::VacuumLost(false)));
    tokio::time::sleep(Duration::from_millis(200)).await;
    let (status, reply) = served.api("POST", "/api/control/reset", None).await;
    assert_eq!(status, 200, "reset after the object is back: {reply}");

    // Again, ended by the e-stop.
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    robot.mark("before-estop");
    let (status, reply) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!(status, 200, "{reply}");
    tokio::time::sleep(Duration::from_millis(100)).await;
    robot.mark("estopped");
    assert!(cup.apply(&CupCommand::Release));
    tokio::time::sleep(Duration::from_millis(300)).await;

    // SIGTERM: the server's last requests are StopMove and a zero Move.
    robot.mark("sigterm");
    served.sigterm();
    assert!(served.wait_exit(Duration::from_secs(10)).is_some(), "exits");
    check_summary(&robot.quit());
}

/// A Move's velocity, or `None` for any other request.
pub(super) fn move_of(r: &Value) -> Option<[f64; 3]> {
    if r[2] != 1008 {
        return None;
    }
    let p: Value = serde_json::from_str(r[4].as_str()?).ok()?;
    Some([f(&p["x"]), f(&p["y"]), f(&p["z"])])
}

pub(super) fn moving(r: &Value) -> bool {
    move_of(r).is_some_and(|v| v.iter().any(|x| *x != 0.0))
}

pub(super) fn stop_move(r: &Value) -> bool {
    r[2] == 1003
}

fn check_summary(summary: &Value) {
    let reqs = summary["requests"].as_array().expect("requests");
    let mark = |name: &str| {
        let at = summary["marks"][name].as_u64();
        usize::try_from(at.unwrap_or_else(|| panic!("no mark {name}"))).expect("fits")
    };
    assert!(reqs.len() > 500, "{} requests", reqs.len());
    // Only the verbs Tandem speaks, each with the SDK's reply policy.
    for r in reqs {
        match r[2].as_i64() {
            Some(1008) => assert_eq!(r[3], true, "Move is noreply: {r}"),
            Some(1 | 1003) => assert_eq!(r[3], false, "a replying call: {r}"),
            _ => panic!("a request Tandem should not send: {r}"),
        }
        if r[2] == 1008 {
            assert!(move_of(r).is_some(), "Move's parameter decodes: {r}");
        }
    }
    let ids: Vec<i64> = reqs.iter().filter_map(|r| r[1].as_i64()).collect();
    assert!(ids.windows(2).all(|w| w[0] < w[1]), "request ids increase");
    let counts = &summary["counts"];
    assert!(counts["Move"].as_u64() > Some(100), "{counts}");
    assert!(counts["StopMove"].as_u64() > Some(3), "{counts}");
    let segment = |a: &str, b: &str| &reqs[mark(a)..mark(b)];
    let stops_in = |s: &[Value]| s.iter().any(stop_move);
    let walks_in = |s: &[Value]| s.iter().any(moving);
    assert!(
        walks_in(&reqs[..mark("driven")]),
        "walked under manual drive"
    );
    assert!(
        stops_in(&reqs[..mark("driven")]),
        "the drive's end sent StopMove"
    );
    assert!(
        walks_in(segment("driven", "rest")),
        "walked under the controller"
    );
    assert!(
        stops_in(segment("driven", "rest")),
        "the stop sent StopMove"
    );
    assert!(
        !walks_in(segment("rest", "restart")),
        "no Move after the stop's ramp"
    );
    assert!(walks_in(segment("restart", "mute")), "walked again");
    assert!(
        stops_in(segment("mute", "stale-held")),
        "the stale robot got StopMove"
    );
    assert!(
        !walks_in(segment("stale", "stale-held")),
        "no Move to a stale robot"
    );
    assert!(
        walks_in(segment("stale-held", "before-vacuum")),
        "walked after the reset"
    );
    assert!(
        stops_in(segment("before-vacuum", "detached-held")),
        "the lost vacuum sent StopMove"
    );
    assert!(
        !walks_in(segment("detached", "detached-held")),
        "no Move to a detached object"
    );
    assert!(
        walks_in(segment("detached-held", "before-estop")),
        "walked after the object was back and reset"
    );
    assert!(
        stops_in(segment("before-estop", "estopped")),
        "the e-stop sent StopMove"
    );
    let after_estop = &reqs[mark("estopped")..];
    assert!(!walks_in(after_estop), "no Move after the e-stop");
    // The close sends StopMove and a zero Move (their order on the wire
    // may change when DDS repairs a lost sample); nothing walks after.
    let at_exit = &reqs[mark("sigterm")..];
    assert!(stops_in(at_exit), "StopMove at SIGTERM");
    assert!(
        at_exit.iter().any(|r| move_of(r) == Some([0.0; 3])),
        "a zero Move at SIGTERM"
    );
    assert!(!walks_in(at_exit), "no walk at SIGTERM");
}
