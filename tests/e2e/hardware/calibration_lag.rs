//! The barrier's lag calibration as a lab runs it, against `tandem serve
//! --backend go1` and the stand-in Go1 at a configured lag: the robot is
//! turned back and forth through the manual drive (`/ws/drive`, the
//! deadman held), the drive is recorded, `POST /api/calibration/lag`
//! measures τ̂ from the yaw rate commanded against the heading the robot
//! reported, and applying it sets exactly the value the fit reported. A
//! drive that does not reverse is refused and applies nothing.

use std::path::Path;
use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serde_json::{Value, json};
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tokio_tungstenite::tungstenite::Message;

use super::rig::{Rig, links_up};
use crate::support::served::TOKEN;
use crate::support::{Scratch, run, tandem};

/// Holds the deadman on `/ws/drive` for `seconds`, streaming `target(t)`
/// = (vx, wz) at 50 Hz, then lets go (the lease runs out, the robot ramps
/// to rest and the manual trial ends).
async fn drive(rig: &Rig, seconds: f64, target: impl Fn(f64) -> (f64, f64)) {
    let url = format!("ws://{}/ws/drive?token={TOKEN}", rig.served.addr);
    let (mut ws, _hello) = crate::support::ws::connect(&url).await;
    let (status, reply) = rig.served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 200, "{reply}");
    let t0 = Instant::now();
    let mut seq = 0u64;
    while t0.elapsed().as_secs_f64() < seconds {
        seq += 1;
        let (vx, wz) = target(t0.elapsed().as_secs_f64());
        let m = json!({"vx": vx, "vy": 0.0, "wz": wz, "seq": seq});
        ws.send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    ws.close(None).await.expect("close");
}

/// The names of the complete trials in `dir`, oldest first; waits until
/// there are `n`.
fn complete_trials(dir: &Path, n: usize) -> Vec<String> {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".trial.json"))
            .filter_map(|e| serde_json::from_slice::<Value>(&std::fs::read(e.path()).ok()?).ok())
            .filter(|t| t["complete"] == true)
            .filter_map(|t| t["name"].as_str().map(str::to_owned))
            .collect();
        names.sort();
        if names.len() >= n {
            return names;
        }
        assert!(
            Instant::now() < deadline,
            "{} trials in {}",
            names.len(),
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The guided lag drive: ±0.5 rad/s on the spot (the drive's limit is
/// 0.6), reversed every second, 9 s: eight reversals.
fn back_and_forth(t: f64) -> (f64, f64) {
    let wz = if ((t / 1.0) as u64).is_multiple_of(2) {
        0.5
    } else {
        -0.5
    };
    (0.0, wz)
}

// The heavy tests' turn is held for the whole test; no task of this
// test takes it, so waiting on it across awaits cannot deadlock.
#[allow(clippy::await_holding_lock)]
async fn measures_the_lag_of_a_robot_lagging(tau: f64) {
    let _turn = crate::support::heavy();
    let scratch = Scratch::new(&format!("calibration-lag-{tau}"));
    let dir = scratch.path("rec");
    let robot = FakeGo1Config {
        time_constant_s: tau,
        ..FakeGo1Config::default()
    };
    let rig = Rig::start_with(
        robot,
        FakeMightyConfig::default(),
        &["--recordings", dir.to_str().expect("utf-8")],
    );
    links_up(&rig.served).await;
    drive(&rig, 9.0, back_and_forth).await;
    let name = complete_trials(&dir, 1).remove(0);
    let (_, list) = rig.served.api("GET", "/api/recordings", None).await;
    eprintln!("recorder dropped {} records", list["dropped"]);
    let (_, before) = rig.served.api("GET", "/api/params", None).await;
    let (status, fit) = rig
        .served
        .api("POST", "/api/calibration/lag", Some(json!({"trial": name})))
        .await;
    assert_eq!(status, 200, "{fit}");
    let tau_hat = num(&fit["tau_hat_s"]);
    eprintln!(
        "lag {tau} s: tau_hat {tau_hat:.4} s, spread {:.4} s, SE {:.4}, R² {:.4}, gain {:.3}, safe {:.4}",
        num(&fit["spread_s"]),
        num(&fit["standard_error_s"]),
        num(&fit["r_squared"]),
        num(&fit["gain"]),
        num(&fit["tau_safe_s"])
    );
    assert!((tau_hat / tau - 1.0).abs() < 0.1, "{tau}: {fit}");
    assert!(num(&fit["r_squared"]) > 0.9, "{fit}");
    assert!(
        fit["segments"].as_array().is_some_and(|s| s.len() >= 3),
        "{fit}"
    );
    let n = fit["curve"]["t_s"].as_array().map_or(0, Vec::len);
    assert!(
        n > 50 && fit["curve"]["fitted"].as_array().map(Vec::len) == Some(n),
        "{fit}"
    );
    let patch = num(&fit["patch"]["tau_hat"]);
    assert_eq!(patch.to_bits(), num(&fit["tau_safe_s"]).to_bits());
    assert!(
        (patch / tau - 1.0).abs() < 0.1,
        "the applied value too: {fit}"
    );
    assert_eq!(fit["applied"], Value::Null, "{fit}");
    let (_, after) = rig.served.api("GET", "/api/params", None).await;
    assert_eq!(before, after, "a fit without apply applies nothing");
    // The CLI reads the same trial the same way.
    let out = scratch.path("lag.json");
    let cli = run(tandem()
        .args(["calibrate", "lag", "--trial"])
        .arg(dir.join(&name))
        .arg("--output")
        .arg(&out));
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(&out).expect("written")).expect("JSON");
    assert_eq!(
        num(&written["tau_hat"]).to_bits(),
        patch.to_bits(),
        "{written}"
    );
    // One action applies it, through the parameters' envelopes.
    let (status, applied) = rig
        .served
        .api(
            "POST",
            "/api/calibration/lag",
            Some(json!({"trial": name, "apply": true})),
        )
        .await;
    assert_eq!(status, 200, "{applied}");
    assert_eq!(num(&applied["patch"]["tau_hat"]).to_bits(), patch.to_bits());
    assert_eq!(
        num(&applied["applied"]["tau_hat"]).to_bits(),
        patch.to_bits()
    );
    let (_, params) = rig.served.api("GET", "/api/params", None).await;
    assert_eq!(
        num(&params["tau_hat"]).to_bits(),
        patch.to_bits(),
        "{params}"
    );
    let mut expected = before.clone();
    expected["tau_hat"] = params["tau_hat"].clone();
    assert_eq!(params, expected, "only tau_hat changed");
    // A drive forward only, never reversed: refused, nothing applied.
    drive(&rig, 1.5, |_| (0.2, 0.0)).await;
    let names = complete_trials(&dir, 2);
    let (status, refused) = rig
        .served
        .api(
            "POST",
            "/api/calibration/lag",
            Some(json!({"trial": names[1], "apply": true})),
        )
        .await;
    assert_eq!(
        (status, refused["field"].clone()),
        (422, json!("trial")),
        "{refused}"
    );
    assert!(
        refused["rule"]
            .as_str()
            .is_some_and(|r| r.contains("nothing to apply")),
        "{refused}"
    );
    let (_, unchanged) = rig.served.api("GET", "/api/params", None).await;
    assert_eq!(unchanged, params, "a refused fit changes nothing");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_lag_drive_measures_a_robot_lagging_150_ms() {
    measures_the_lag_of_a_robot_lagging(0.15).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_lag_drive_measures_a_robot_lagging_300_ms() {
    measures_the_lag_of_a_robot_lagging(0.3).await;
}
