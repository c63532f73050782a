//! Manual drive on the go1 backend against the stand-in Go1:
//! while the console holds the deadman the robot gets walk HighCmds at the
//! drive's velocity, reached as a ramp; when the console falls silent the
//! lease runs out, the stop ramp brings the walk command to zero and only
//! zero commands follow.

use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serde_json::json;
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tokio_tungstenite::tungstenite::Message;

use serde_json::Value;

use super::rig::{Rig, f, links_up, records_until, walk_velocity};
use super::safety::{assert_only_zero_from, robot_sent};
use crate::support::served::TOKEN;
use crate::support::ws::next_json;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_deadman_walks_the_go1_and_its_silence_stops_it() {
    let rig = Rig::start(FakeGo1Config::default(), FakeMightyConfig::default());
    let mut telemetry = rig.telemetry().await;
    // Both links up before the drive (a stale link would end it).
    links_up(&rig.served).await;
    let url = format!("ws://{}/ws/drive?token={TOKEN}", rig.served.addr);
    let (mut ws, _) = tokio_tungstenite::connect_async(url)
        .await
        .expect("connect");
    let hello = next_json(&mut ws).await.expect("hello");
    assert_eq!(hello["type"], "hello");
    let (status, reply) = rig.served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 200, "{reply}");
    let target = 0.2_f32;
    let until = Instant::now() + Duration::from_millis(700);
    let mut seq = 0;
    while Instant::now() < until {
        seq += 1;
        let m = json!({"vx": target, "vy": 0.0, "wz": 0.0, "seq": seq});
        ws.send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Silence: lease (150 ms) + stop ramp (0.2 m/s at 2 m/s²: 100 ms).
    tokio::time::sleep(Duration::from_millis(450)).await;
    let sent = robot_sent(&rig).await;
    // Time for the zero commands that follow to reach the stand-in, which
    // lags on a busy machine.
    tokio::time::sleep(Duration::from_millis(400)).await;
    let cmds = rig.robot.commands();
    let walks: Vec<f32> = cmds
        .iter()
        .filter_map(walk_velocity)
        .map(|v| v[0])
        .collect();
    let peak = walks.iter().copied().fold(0.0_f32, f32::max);
    assert!(
        (peak - target).abs() < 1e-4,
        "walked at the target: peak {peak}"
    );
    // Up as a ramp, never a step: judged on the loop's own records (what
    // it sent, with the real dt of each tick), since on a busy machine the
    // stand-in may miss packets and see a larger step between two it got.
    let mut seen_manual = false;
    let manual: Vec<Value> = records_until(&mut telemetry, Duration::from_secs(5), |r| {
        seen_manual |= r["control"] == "manual";
        seen_manual && r["control"] == "idle"
    })
    .await
    .into_iter()
    .filter(|r| r["control"] == "manual")
    .collect();
    assert!(manual.len() > 100, "{} manual records", manual.len());
    for w in manual.windows(2) {
        if f(&w[1]["seq"]) != f(&w[0]["seq"]) + 1.0 {
            continue;
        }
        let step = f(&w[1]["v"][0]) - f(&w[0]["v"][0]);
        let limit = 1.0 * f(&w[1]["dt"]) + 1e-9;
        assert!(
            step.abs() <= limit,
            "a step of {step} in {} s",
            f(&w[1]["dt"])
        );
    }
    assert_only_zero_from(&rig, sent, "the lease ran out and the ramp ended", 50);
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "idle", "{state}");
}
