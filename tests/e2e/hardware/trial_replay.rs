//! A go1-backend trial replays cell for cell: the real server
//! against the stand-in robot and cup, a mid-trial PATCH, the person's pull
//! and turn changing, then the vacuum lost (a detachment ends the trial);
//! `tandem replay --trial` reproduces every cell of its CSV.

use std::time::Duration;

use serde_json::json;
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tandem_standins::simulated_cup::CupInput;

use super::rig::{Rig, records_until, start_running};
use crate::server::trial_replay::{assert_replays_exactly, finished_trial};
use crate::support::Scratch;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_go1_trial_with_a_detachment_replays_cell_for_cell() {
    let scratch = Scratch::new("go1-trial-replay");
    let dir = scratch.path("rec");
    let rig = Rig::start_with(
        FakeGo1Config::default(),
        FakeMightyConfig {
            initial: CupInput {
                pull_n: 15.0,
                turn_nm: 0.1,
                chamber_forces_n: None,
                vacuum_lost: false,
            },
            ..FakeMightyConfig::default()
        },
        &["--recordings", dir.to_str().expect("utf8")],
    );
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (s, b) = rig
        .served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"k1": 12.0, "damping_mode": "high"})),
        )
        .await;
    assert_eq!(s, 200, "{b}");
    assert!(rig.cup.apply(&CupCommand::AddTurn(0.4)));
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(rig.cup.apply(&CupCommand::Pull(25.0)));
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(rig.cup.apply(&CupCommand::VacuumLost(true)));
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "detached"
    })
    .await;

    let (name, trial) = finished_trial(&dir).await;
    assert_eq!(trial["backend"], "go1");
    assert!(trial["calibration"].is_object(), "{}", trial["calibration"]);
    let kinds: Vec<&str> = trial["events"]
        .as_array()
        .expect("events")
        .iter()
        .filter_map(|e| e["kind"].as_str())
        .collect();
    assert!(kinds.contains(&"detached"), "{kinds:?}");
    assert!(kinds.contains(&"param"), "{kinds:?}");
    assert_eq!(trial["loop"]["records_lost"], 0);
    assert_eq!(trial["metrics"]["detached"], true, "{}", trial["metrics"]);
    assert_replays_exactly(&dir, &name, &scratch.path("replayed.csv"));
}
