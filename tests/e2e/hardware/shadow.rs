//! Shadow mode end to end: `tandem serve --backend go1 --shadow` against
//! the stand-in Go1 and cup. The stand-in robot receives only stand
//! commands whatever the force, the parameters or the barrier mode, while
//! the telemetry carries what the controller would command; the shadow
//! trial is recorded, marked shadow in `trial.json` and the MCAP, and
//! replays cell for cell. Leaving shadow over REST is refused on each of
//! its rules, and taken once they all hold.

use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tandem_core::go1::Mode;
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tandem_standins::simulated_cup::CupInput;

use super::rig::{Rig, f, moving, records_for, start_running};
use crate::server::trial_replay::{assert_replays_exactly, finished_trial};
use crate::support::Scratch;
use crate::support::served::Served;

const PULL: CupInput = CupInput {
    pull_n: 10.0,
    turn_nm: 0.1,
    chamber_forces_n: None,
    vacuum_lost: false,
};

fn shadow_rig(extra: &[&str]) -> Rig {
    let mut args = vec!["--shadow"];
    args.extend_from_slice(extra);
    Rig::start_with(
        FakeGo1Config::default(),
        FakeMightyConfig {
            initial: PULL,
            ..FakeMightyConfig::default()
        },
        &args,
    )
}

async fn state(served: &Served) -> Value {
    served.api("GET", "/api/state", None).await.1
}

/// The state once `what` holds of it (10 s at most).
async fn state_until(served: &Served, what: impl Fn(&Value) -> bool) -> Value {
    let start = Instant::now();
    loop {
        let s = state(served).await;
        if what(&s) {
            return s;
        }
        assert!(start.elapsed() < Duration::from_secs(10), "never: {s}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn links_ok(s: &Value) -> bool {
    s["links"]["robot"] == "ok" && s["links"]["sensor"] == "ok"
}

async fn set_shadow(served: &Served, shadow: bool) -> (u16, String) {
    served
        .api_text("PUT", "/api/shadow", Some(json!({"shadow": shadow})))
        .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn in_shadow_the_stand_in_go1_receives_only_stand_commands() {
    let scratch = Scratch::new("go1-shadow");
    let dir = scratch.path("rec");
    let rig = shadow_rig(&["--recordings", dir.to_str().expect("utf8")]);
    let mut ws = rig.telemetry().await;
    assert_eq!(state(&rig.served).await["shadow"], true, "--shadow");
    start_running(&rig.served).await;
    // Forces, parameters and barrier modes; each held a while.
    let steps = [
        (json!({"damping_mode": "high"}), CupCommand::Pull(12.0)),
        (
            json!({"bap": true, "bap_mode": "predictive", "damping_mode": "low"}),
            CupCommand::AddTurn(0.4),
        ),
        (
            json!({"bap_mode": "adaptive", "damping_mode": "variable", "k1": 12.0}),
            CupCommand::Pull(6.0),
        ),
        (
            json!({"bap": false, "bap_mode": "paper"}),
            CupCommand::Turn(-0.3),
        ),
    ];
    let mut records = Vec::new();
    for (patch, cup) in steps {
        let (status, body) = rig
            .served
            .api_text("PATCH", "/api/params", Some(patch))
            .await;
        assert_eq!(status, 200, "{body}");
        assert!(rig.cup.apply(&cup));
        records.extend(records_for(&mut ws, Duration::from_millis(300)).await);
    }
    let (status, body) = rig.served.api_text("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{body}");
    records.extend(records_for(&mut ws, Duration::from_millis(800)).await);

    // The telemetry is the controller's: it would walk, and turn.
    assert!(records.iter().all(|r| r["shadow"] == true), "a live tick");
    let running: Vec<&Value> = records
        .iter()
        .filter(|r| r["control"] == "running")
        .collect();
    assert!(running.len() > 400, "{} running ticks", running.len());
    let fastest = running.iter().map(|r| f(&r["v"][0])).fold(0.0, f64::max);
    assert!(fastest > 0.05, "the would-be command: {fastest} m/s");
    assert!(
        running.iter().any(|r| f(&r["v"][2]).abs() > 0.01),
        "no turn"
    );
    // The robot got only stand, and stood.
    let cmds = rig.robot.commands();
    assert!(cmds.len() > 1000, "{} commands", cmds.len());
    let moved: Vec<_> = cmds.iter().filter(|c| moving(c)).collect();
    assert!(
        moved.is_empty(),
        "{} moving commands: {:?}",
        moved.len(),
        moved[0]
    );
    assert!(cmds.iter().all(|c| c.cmd.mode == Mode::IDLE), "all stand");
    let robot = rig.robot.robot().expect("a robot");
    let pose = robot.pose_world();
    assert!(
        pose[0].abs() < 1e-3 && pose[1].abs() < 1e-3,
        "it moved: {pose:?}"
    );

    // A shadow trial is a trial: recorded, marked, replayable.
    let (name, trial) = finished_trial(&dir).await;
    assert_eq!(trial["shadow"], true, "{}", trial["shadow"]);
    let metadata = crate::support::mcap_trial_metadata(&dir.join(format!("{name}.mcap")));
    assert_eq!(metadata.get("shadow").map(String::as_str), Some("true"));
    assert_replays_exactly(&dir, &name, &scratch.path("replayed.csv"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn leaving_shadow_is_refused_on_every_rule_then_taken() {
    let rig = shadow_rig(&[]);
    let served = &rig.served;
    state_until(served, |s| links_ok(s) && s["shadow"] == true).await;
    let (status, body) = served
        .api_text("PUT", "/api/shadow", Some(json!({"shadow": "off"})))
        .await;
    assert_eq!(status, 400, "{body}");
    assert!(body.contains("shadow"), "{body}");

    // A silent robot: its link goes stale.
    rig.robot.set_muted(true);
    state_until(served, |s| s["links"]["robot"] != "ok").await;
    let (status, body) = set_shadow(served, false).await;
    assert_eq!(status, 409, "{body}");
    assert!(body.contains("both links are ok"), "{body}");
    rig.robot.set_muted(false);
    // A stalled cup: its link goes stale.
    assert!(rig.cup.apply(&CupCommand::Stall(true)));
    state_until(served, |s| s["links"]["sensor"] != "ok").await;
    let (status, body) = set_shadow(served, false).await;
    assert_eq!(status, 409, "{body}");
    assert!(body.contains("links.sensor is"), "{body}");
    assert!(rig.cup.apply(&CupCommand::Stall(false)));
    state_until(served, links_ok).await;
    // A robot that reports lying down (damping).
    rig.robot.set_reported_mode(Some(Mode::DAMPING));
    tokio::time::sleep(Duration::from_millis(100)).await;
    let (status, body) = set_shadow(served, false).await;
    assert_eq!(status, 409, "{body}");
    assert!(body.contains("standing still"), "{body}");
    rig.robot.set_reported_mode(None);
    // The controller running (in shadow): stop first; no manual drive.
    start_running(served).await;
    let (status, body) = set_shadow(served, false).await;
    assert_eq!(status, 409, "{body}");
    assert!(body.contains("stop first"), "{body}");
    let (status, body) = served.api_text("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{body}");
    assert!(rig.cup.apply(&CupCommand::Release));
    let (status, body) = served.api_text("POST", "/api/control/manual", None).await;
    assert_eq!(status, 409, "{body}");
    assert!(body.contains("shadow"), "{body}");
    assert_eq!(state(served).await["shadow"], true, "every refusal kept it");
    assert!(!rig.robot.commands().iter().any(moving), "nothing moved");

    // Every rule met: live, and a start walks the robot.
    tokio::time::sleep(Duration::from_millis(800)).await;
    let (status, body) = set_shadow(served, false).await;
    assert_eq!(status, 200, "{body}");
    let reply: Value = serde_json::from_str(&body).expect("json");
    assert_eq!(reply["shadow"], false);
    assert_eq!(state(served).await["shadow"], false);
    assert!(rig.cup.apply(&CupCommand::Pull(10.0)));
    start_running(served).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(rig.robot.commands().iter().any(moving), "live walks");
}
