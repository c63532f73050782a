//! Time, measured, end to end: against the stand-in cup at a known rate
//! and the stand-in Go1 at a known lag, every record's held-sample age is
//! within one sensor period (plus the reader's and the tick's margin) and
//! its robot-state age within a few ticks; turned back and forth by manual
//! drive, the robot's lag is measured, and `GET /api/state` warns when it
//! differs from τ̂ (the default 0.1 s) and not when it matches.

use std::time::Duration;

use futures_util::SinkExt;
use serde_json::{Value, json};
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tokio_tungstenite::tungstenite::Message;

use super::rig::{Rig, f, links_up, records_for};
use crate::support::heavy;
use crate::support::served::TOKEN;
use crate::support::ws::next_json;

/// The stand-in cup's rate: 50 Hz, one sample each 20 ms.
const CUP_HZ: f64 = 50.0;

/// The `p`-quantile of `values` (sorted in place).
fn quantile(values: &mut [f64], p: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let k = ((values.len() - 1) as f64 * p).round() as usize;
    values[k]
}

/// Turns the robot on the spot by manual drive, ±0.6 rad/s every 0.5 s
/// for `seconds`, and returns the telemetry meanwhile.
async fn turn_back_and_forth(rig: &Rig, seconds: f64) -> Vec<Value> {
    let mut telemetry = rig.telemetry().await;
    links_up(&rig.served).await;
    let url = format!("ws://{}/ws/drive?token={TOKEN}", rig.served.addr);
    let (mut drive, _) = tokio_tungstenite::connect_async(url)
        .await
        .expect("connect");
    assert_eq!(next_json(&mut drive).await.expect("hello")["type"], "hello");
    let (status, reply) = rig.served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 200, "{reply}");
    let mut records = Vec::new();
    let messages = (seconds / 0.02) as u64;
    for seq in 1..=messages {
        let wz = if (seq / 25) % 2 == 0 { 0.6 } else { -0.6 };
        let m = json!({"vx": 0.0, "vy": 0.0, "wz": wz, "seq": seq});
        drive
            .send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        records.extend(records_for(&mut telemetry, Duration::from_millis(20)).await);
    }
    records
}

fn ages(records: &[Value], key: &str) -> Vec<f64> {
    records
        .iter()
        .filter_map(|r| r[key].as_f64())
        .collect::<Vec<_>>()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// Timing figures: the heavy tests' turn is held for the whole test (no
// task of this test takes it, so holding it across awaits cannot
// deadlock), then the rig's.
#[allow(clippy::await_holding_lock)]
async fn ages_are_sane_and_a_matching_lag_does_not_warn() {
    let _heavy = heavy();
    let rig = Rig::start(
        FakeGo1Config::default(),
        FakeMightyConfig {
            rate_hz: CUP_HZ,
            ..FakeMightyConfig::default()
        },
    );
    let records = turn_back_and_forth(&rig, 3.0).await;
    assert!(records.len() > 1000, "{} records", records.len());

    // The held sample is at most one period old, plus the reader's and
    // the tick's share (the 99th percentile: a busy 2-core machine delays
    // the stand-in's writes now and then); a fresh one is new.
    let mut sample = ages(&records, "sample_age");
    assert!(sample.len() > 1000, "records without a sample age");
    let fresh: Vec<f64> = records
        .iter()
        .filter(|r| r["sample_fresh"] == true)
        .filter_map(|r| r["sample_age"].as_f64())
        .collect();
    let mut fresh = fresh;
    let fresh_p50 = quantile(&mut fresh, 0.5);
    let p99 = quantile(&mut sample, 0.99);
    let max = quantile(&mut sample, 1.0);
    eprintln!("sample age: fresh p50 {fresh_p50:.4} s, p99 {p99:.4} s, max {max:.4} s");
    assert!(fresh_p50 < 0.003, "a fresh sample's age {fresh_p50}");
    assert!(p99 <= 1.0 / CUP_HZ + 0.01, "p99 {p99}");
    assert!(max < 0.3, "the link would be stale: {max}");
    // The stand-in Go1 answers every command: its state is a tick or two
    // old (the link stamps a state when the tick drains it: 2 ms steps).
    let mut state = ages(&records, "state_age");
    let p99 = quantile(&mut state, 0.99);
    let max = quantile(&mut state, 1.0);
    eprintln!("state age: p99 {p99:.4} s, max {max:.4} s");
    assert!(p99 <= 0.01, "p99 {p99}");
    assert!(max < 0.1, "the link would be down: {max}");
    // The robot's velocity is reported, and it turned.
    let turning = records
        .iter()
        .filter(|r| f(&r["robot_velocity"][2]).abs() > 0.3)
        .count();
    assert!(turning > 200, "{turning} records turning");

    let (_, s) = rig.served.api("GET", "/api/state", None).await;
    let lag = &s["lag"];
    eprintln!("lag at time constant 0.1 s: {lag}");
    assert_eq!(lag["axes"][2]["status"], "measured", "{lag}");
    let measured = f(&lag["measured_s"]);
    assert!((measured - 0.1).abs() < 0.025, "measured {measured}");
    assert_eq!(lag["warning"], Value::Null, "{lag}");
    assert_eq!(f(&lag["tau_hat_s"]), 0.1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[allow(clippy::await_holding_lock)] // as above
async fn a_robot_slower_than_tau_hat_warns() {
    let _heavy = heavy();
    let rig = Rig::start(
        FakeGo1Config {
            time_constant_s: 0.3,
            ..FakeGo1Config::default()
        },
        FakeMightyConfig::default(),
    );
    let (_, s) = rig.served.api("GET", "/api/state", None).await;
    assert_eq!(s["lag"]["warning"], Value::Null, "standing says nothing");
    let _ = turn_back_and_forth(&rig, 3.0).await;
    let (_, s) = rig.served.api("GET", "/api/state", None).await;
    let lag = &s["lag"];
    eprintln!("lag at time constant 0.3 s: {lag}");
    let measured = f(&lag["measured_s"]);
    assert!((measured - 0.3).abs() < 0.06, "measured {measured}");
    assert_eq!(lag["warning"], "tau_hat_too_short", "{lag}");
    // Set τ̂ to the robot's lag: the warning goes.
    let (status, body) = rig
        .served
        .api("PATCH", "/api/params", Some(json!({"tau_hat": 0.3})))
        .await;
    assert_eq!(status, 200, "{body}");
    let (_, s) = rig.served.api("GET", "/api/state", None).await;
    assert_eq!(s["lag"]["warning"], Value::Null, "{}", s["lag"]);
}
