//! More stop paths of `tandem serve --backend go2` against the Go2 built
//! on Unitree's SDK2: a panic while walking, and shadow mode.

use std::time::Duration;

use serde_json::json;
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};

use super::robot::{move_of, moving, stop_move};
use super::sdk_go2::SdkGo2;
use super::sdk2_python;
use crate::hardware::rig::start_running;
use crate::support::netns;
use crate::support::served::{Served, serve_command};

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
                .env("TANDEM_TEST_PANIC_AFTER_MS", "6000");
            let mut served = Served::spawn(&mut cmd);
            assert!(cup.apply(&CupCommand::Pull(10.0)));
            start_running(&served).await;
            let status = served
                .wait_exit(Duration::from_secs(15))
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
