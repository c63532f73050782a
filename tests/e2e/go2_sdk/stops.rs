//! More stop paths of `tandem serve --backend go2` against the Go2 built
//! on Unitree's SDK2: a panic while walking, and shadow mode.

use std::time::Duration;

use futures_util::SinkExt;
use serde_json::json;
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};
use tokio_tungstenite::tungstenite::Message;

use super::robot::{move_of, moving, stop_move};
use super::sdk_go2::SdkGo2;
use super::sdk2_python;
use crate::hardware::rig::start_running;
use crate::support::netns;
use crate::support::served::{Served, TOKEN, serve_command};

/// A panic while the Go2 walks: the panic hook forces the link's stop and
/// waits for its StopMove to leave before the process dies, so the SDK
/// robot's last requests are StopMove and a zero Move after a walk.
#[test]
fn a_panic_while_walking_ends_in_stop_move() {
    if !netns::inside("go2_sdk::stops::a_panic_while_walking_ends_in_stop_move") {
        return;
    }
    let Some(python) = sdk2_python() else { return };
    tokio::runtime::Runtime::new()
        .expect("runtime")
        .block_on(async {
            let robot = SdkGo2::spawn(&python);
            robot.event("ready", Duration::from_secs(30));
            let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
            let mut cmd = serve_command("127.0.0.1:0");
            cmd.args(["--backend", "go2", "--sensor"])
                .arg(cup.slave_path())
                // Time for the links, the pre-flight's 3 s window and a
                // walk on a loaded machine before the panic.
                .env("TANDEM_TEST_PANIC_AFTER_MS", "12000");
            let mut served = Served::spawn(&mut cmd);
            assert!(cup.apply(&CupCommand::Pull(10.0)));
            start_running(&served).await;
            let status = served
                .wait_exit(Duration::from_secs(25))
                .expect("dies after the injected panic");
            assert_eq!(status.code(), Some(101), "{status:?}");
            let summary = robot.quit();
            let reqs = summary["requests"].as_array().expect("requests");
            assert!(reqs.iter().any(moving), "it walked before the panic");
            let last_walk = reqs.iter().rposition(moving).expect("a walk");
            let after = &reqs[last_walk..];
            assert!(
                after.iter().any(stop_move),
                "StopMove after the last walk: {after:?}"
            );
            assert!(
                !reqs.last().is_some_and(moving),
                "the last request is no walk"
            );
        });
}

/// Shadow mode on the Go2: the controller runs on the pushed cup, the
/// robot is sent only stops (StopMove and zero Moves) until the operator
/// stops and leaves shadow; started again, it walks.
#[test]
fn shadow_on_the_go2_sends_only_stops() {
    if !netns::inside("go2_sdk::stops::shadow_on_the_go2_sends_only_stops") {
        return;
    }
    let Some(python) = sdk2_python() else { return };
    tokio::runtime::Runtime::new()
        .expect("runtime")
        .block_on(async {
            let mut robot = SdkGo2::spawn(&python);
            robot.event("ready", Duration::from_secs(30));
            let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
            let mut cmd = serve_command("127.0.0.1:0");
            cmd.args(["--backend", "go2", "--shadow", "--sensor"])
                .arg(cup.slave_path());
            let served = Served::spawn(&mut cmd);
            assert!(cup.apply(&CupCommand::Pull(10.0)));
            start_running(&served).await;
            robot.mark("shadow");
            tokio::time::sleep(Duration::from_millis(600)).await;
            let (_, s) = served.api("GET", "/api/state", None).await;
            assert_eq!(
                (s["shadow"].as_bool(), s["control"].as_str()),
                (Some(true), Some("running")),
                "{s}"
            );
            robot.mark("shadowed");
            let (status, reply) = served.api("POST", "/api/control/stop", None).await;
            assert_eq!(status, 200, "{reply}");
            served
                .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
                .await;
            // The stop's ramp is over (2 m/s² from at most 1 m/s).
            tokio::time::sleep(Duration::from_millis(800)).await;
            let (status, reply) = served
                .api("PUT", "/api/shadow", Some(json!({"shadow": false})))
                .await;
            assert_eq!(status, 200, "leave shadow: {reply}");
            start_running(&served).await;
            tokio::time::sleep(Duration::from_millis(400)).await;
            robot.mark("live");
            let summary = robot.quit();
            let reqs = summary["requests"].as_array().expect("requests");
            let at =
                |n: &str| usize::try_from(summary["marks"][n].as_u64().expect(n)).expect("fits");
            let shadowed = &reqs[at("shadow")..at("shadowed")];
            assert!(!shadowed.iter().any(moving), "a walk in shadow");
            assert!(
                shadowed.iter().any(|r| move_of(r) == Some([0.0; 3])),
                "zero Moves in shadow"
            );
            assert!(
                reqs[at("shadowed")..at("live")].iter().any(moving),
                "walks once live"
            );
        });
}

/// A second Go2 service on the domain (here `tandem fake-go2` beside the
/// SDK's Go2): Tandem's Moves would reach both, whichever robot's state it
/// read, so the link reads `down` while another writer of the state is
/// heard, and nothing walks, neither a Start nor manual drive; once it is
/// gone the link comes back.
#[test]
fn a_second_robot_on_the_domain_holds_everything() {
    if !netns::inside("go2_sdk::stops::a_second_robot_on_the_domain_holds_everything") {
        return;
    }
    let Some(python) = sdk2_python() else { return };
    tokio::runtime::Runtime::new()
        .expect("runtime")
        .block_on(async {
            let mut robot = SdkGo2::spawn(&python);
            robot.event("ready", Duration::from_secs(30));
            let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
            let mut cmd = serve_command("127.0.0.1:0");
            cmd.args(["--backend", "go2", "--sensor"])
                .arg(cup.slave_path());
            let served = Served::spawn(&mut cmd);
            crate::hardware::rig::links_up(&served).await;
            robot.mark("alone");
            let other = crate::support::child::Killed(
                crate::support::tandem()
                    .arg("fake-go2")
                    .stdout(std::process::Stdio::null())
                    .spawn()
                    .expect("fake-go2"),
            );
            let s = served
                .state_until(Duration::from_secs(10), |s| {
                    s["links"]["robot"] == "down" && s["hardware"]["go2"]["contested"] == true
                })
                .await;
            assert!(s["hardware"]["go2"]["foreign"].as_u64() > Some(0), "{s}");
            robot.mark("contested");
            assert!(cup.apply(&CupCommand::Pull(10.0)));
            let (status, body) = served.api_text("POST", "/api/control/start", None).await;
            let (_, after) = served.api("GET", "/api/state", None).await;
            assert!(
                status != 200 || after["control"] != "running",
                "a start on a contested link: {status} {body} {after}"
            );
            // Manual drive: whatever the API allows, the robot is not driven.
            let url = format!("ws://{}/ws/drive?token={TOKEN}", served.addr);
            let (mut drive, _) = tokio_tungstenite::connect_async(url).await.expect("drive");
            let _ = served.api_text("POST", "/api/control/manual", None).await;
            for seq in 1..25 {
                let m = json!({"vx": 0.25, "vy": 0.0, "wz": 0.2, "seq": seq});
                let _ = drive.send(Message::Text(m.to_string().into())).await;
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            drop(drive);
            robot.mark("held");
            drop(other);
            served
                .state_until(Duration::from_secs(10), |s| s["links"]["robot"] == "ok")
                .await;
            let summary = robot.quit();
            let reqs = summary["requests"].as_array().expect("requests");
            let at =
                |n: &str| usize::try_from(summary["marks"][n].as_u64().expect(n)).expect("fits");
            assert!(
                !reqs[at("contested")..at("held")].iter().any(moving),
                "a walk while another robot shared the domain"
            );
            assert!(
                reqs[at("contested")..at("held")]
                    .iter()
                    .any(|r| move_of(r) == Some([0.0; 3])),
                "the stop went on being sent"
            );
        });
}
