//! Every trial replays cell for cell, however it started: in each barrier
//! mode (off, paper, predictive, adaptive), started at rest after a reset,
//! started warm (a second start, no reset) with a live mode switch in it,
//! and started right after a manual drive that turned the robot. A warm
//! start used to replay from an estimator at rest while the pose was not:
//! the predictor's f̂ was off by about ŝ·θ₀ from row 1 and the predictive
//! replay spun at the ω clamp. The trial's start snapshot now carries the
//! predictor and the online estimate, and `tandem replay --trial` exits
//! non-zero when a cell differs.

use std::path::Path;
use std::time::Duration;

use futures_util::SinkExt;
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

use super::Served;
use super::trial_replay::assert_replays_exactly;
use crate::support::Scratch;
use crate::support::served::TOKEN;

/// The barrier modes as parameter patches, and the mode each switches to
/// live in its warm trial.
const MODES: [(&str, &str); 4] = [
    ("off", r#"{"bap": false}"#),
    ("paper", r#"{"bap": true, "bap_mode": "paper"}"#),
    ("predictive", r#"{"bap": true, "bap_mode": "predictive"}"#),
    ("adaptive", r#"{"bap": true, "bap_mode": "adaptive"}"#),
];

async fn ok(served: &Served, method: &str, path: &str, body: Option<Value>) -> Value {
    let (s, b) = served.api(method, path, body).await;
    assert_eq!(s, 200, "{method} {path}: {b}");
    b
}

/// Applies a patch given as JSON text.
async fn apply(served: &Served, patch: &str) {
    let body = serde_json::from_str(patch).expect("patch");
    ok(served, "PATCH", "/api/params", Some(body)).await;
}

/// A trial: the operator's hand leads with a pull and a twist for `ms`
/// (sent every 100 ms: a hand lets go 500 ms after its last input),
/// `switch` applied half way; then the hand lets go, the operator's stop,
/// and the ramp to rest.
async fn trial(served: &Served, ms: u64, switch: Option<&str>) {
    ok(served, "POST", "/api/control/start", None).await;
    let hand = json!({"fx": 5.0, "fy": 1.0, "tau": 0.3});
    for k in 0..ms / 100 {
        ok(served, "POST", "/api/sim/hand", Some(hand.clone())).await;
        if k == ms / 200
            && let Some(patch) = switch
        {
            apply(served, patch).await;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    ok(
        served,
        "POST",
        "/api/sim/hand",
        Some(json!({"fx": 0.0, "fy": 0.0, "tau": 0.0})),
    )
    .await;
    ok(served, "POST", "/api/control/stop", None).await;
    served
        .state_until(Duration::from_secs(5), |s| s["control"] == "idle")
        .await;
    // The ramp's end, and the hand's zero (it lasts 500 ms) waited out,
    // so the next start finds no preload.
    tokio::time::sleep(Duration::from_millis(550)).await;
}

/// A manual drive that turns the robot for `ms`, released.
async fn turn_by_hand(served: &Served, ms: u64) {
    ok(served, "POST", "/api/control/manual", Some(json!({}))).await;
    let (mut console, _) =
        crate::support::ws::connect(&format!("ws://{}/ws/drive?token={TOKEN}", served.addr)).await;
    let until = std::time::Instant::now() + Duration::from_millis(ms);
    let mut seq = 0u64;
    while std::time::Instant::now() < until {
        seq += 1;
        let target = json!({"vx": 0.1, "vy": 0.0, "wz": 0.4, "seq": seq});
        console
            .send(Message::Text(target.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    console
        .send(Message::Text(json!({"released": true}).to_string().into()))
        .await
        .expect("release");
    served
        .state_until(Duration::from_secs(5), |s| s["control"] == "idle")
        .await;
    tokio::time::sleep(Duration::from_millis(300)).await;
}

/// The complete admittance trials in `dir`, by name.
fn admittance_trials(dir: &Path) -> Vec<(String, Value)> {
    let mut out: Vec<(String, Value)> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(Result::ok)
        .filter_map(|e| {
            let file = e.file_name().to_string_lossy().into_owned();
            let name = file.strip_suffix(".trial.json")?.to_owned();
            let v: Value = serde_json::from_str(&std::fs::read_to_string(e.path()).ok()?).ok()?;
            (v["complete"] == true && v["kind"] == "admittance").then_some((name, v))
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// Twelve live trials and their debug-build replays take both cores: the
// heavy tests' turn is held for the whole test (no task of this test
// takes it, so waiting on it across awaits cannot deadlock), so a
// timing-sensitive test does not run beside it.
#[allow(clippy::await_holding_lock)]
async fn trials_replay_exactly_cold_warm_switched_and_after_manual_drive_in_every_mode() {
    let _turn = crate::support::heavy();
    let scratch = Scratch::new("trial-replay-warm");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    for (k, (mode, patch)) in MODES.iter().enumerate() {
        let next = MODES[(k + 1) % MODES.len()].1;
        // Cold: a reset clears the controller and its estimators.
        ok(&served, "POST", "/api/control/reset", Some(json!({}))).await;
        apply(&served, patch).await;
        trial(&served, 600, None).await;
        // Warm: started again without a reset, switched live.
        trial(&served, 600, Some(next)).await;
        apply(&served, patch).await;
        // After a manual drive that turned the robot.
        turn_by_hand(&served, 400).await;
        trial(&served, 600, None).await;
        eprintln!("{mode}: three trials recorded");
    }
    // Every trial file complete (the last written at its stop).
    let start = std::time::Instant::now();
    let trials = loop {
        let t = admittance_trials(&dir);
        if t.len() == 3 * MODES.len() || start.elapsed() > Duration::from_secs(10) {
            break t;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(
        trials.len(),
        3 * MODES.len(),
        "{:?}",
        trials.iter().map(|t| &t.0).collect::<Vec<_>>()
    );
    let mut warm = 0;
    for (name, record) in &trials {
        let initial = &record["initial"]["controller"];
        warm += usize::from(initial["pose"] != json!([0.0, 0.0, 0.0]));
        assert_replays_exactly(&dir, name, &scratch.path(&format!("{name}.replayed.csv")));
    }
    // Two of each mode's three started away from the origin.
    assert!(warm >= 2 * MODES.len(), "warm starts: {warm}");

    // One cell changed in a recording: the replay says so and exits
    // non-zero, so a script that trusts the exit status is told.
    let (name, _) = &trials[1];
    let csv = dir.join(format!("{name}.csv"));
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let cells: Vec<&str> = lines[3].split(',').collect();
    let changed: Vec<String> = cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            if i == 1 {
                format!("{c}1")
            } else {
                (*c).to_owned()
            }
        })
        .collect();
    lines[3] = changed.join(",");
    std::fs::write(&csv, lines.join("\n") + "\n").expect("write");
    let out = crate::support::run(
        crate::support::tandem()
            .args(["replay", "--trial"])
            .arg(dir.join(name))
            .arg("--output")
            .arg(scratch.path("tampered.replayed.csv")),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success(),
        "a differing replay exits non-zero: {err}"
    );
    assert!(
        err.contains("rows differ") && err.contains("data row 3"),
        "{err}"
    );
}
