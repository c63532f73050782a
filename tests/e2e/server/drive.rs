//! Manual drive end to end on the sim backend: `POST
//! /api/control/manual`, a console on `/ws/drive`, the commanded velocity
//! in telemetry. The lease's exact tick is the supervisor's (core tests);
//! here the wiring: a console that stops sending or closes its socket
//! ramps the robot to rest and idle; a second console is refused and the
//! first keeps control; NaN and 1e9 are refused, counted and move
//! nothing; an e-stop while driving is zero at once and latched; a start
//! while driving is 409.

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use super::*;

type Console = crate::support::ws::Ws;

/// A console on `/ws/drive`, past its hello (which carries the limits).
async fn console(served: &Served) -> (Console, Value) {
    crate::support::ws::connect(&format!("ws://{}/ws/drive?token={TOKEN}", served.addr)).await
}

async fn send(ws: &mut Console, v: Value) {
    ws.send(Message::Text(v.to_string().into()))
        .await
        .expect("send");
}

/// Holds the deadman: `vx` every 20 ms (50 Hz) for `ms`, from `seq`.
async fn hold(ws: &mut Console, vx: f64, ms: u64, seq: &mut u64) {
    let until = std::time::Instant::now() + Duration::from_millis(ms);
    while std::time::Instant::now() < until {
        *seq += 1;
        send(ws, json!({"vx": vx, "vy": 0.0, "wz": 0.0, "seq": *seq})).await;
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

fn vx(r: &Value) -> f64 {
    r["v"][0].as_f64().expect("v")
}

/// Enters manual drive.
async fn enter(served: &Served) {
    let (status, reply) = served
        .api("POST", "/api/control/manual", Some(json!({})))
        .await;
    assert_eq!(status, 200, "{reply}");
    assert_eq!(reply["control"], "manual");
}

/// Reads telemetry until the robot is at rest and idle; the records read.
async fn until_rest(telemetry: &mut Ws) -> Vec<Value> {
    records_until(telemetry, Duration::from_secs(3), |r| {
        r["control"] == "idle" && vx(r) == 0.0
    })
    .await
}

/// The velocity came down as a ramp (each tick a bounded step), reached
/// zero within `within_s` of the last record at speed, and the mode went
/// idle.
fn ramped_down(records: &[Value], cap: f64, within_s: f64) {
    let last_fast = records
        .iter()
        .rposition(|r| vx(r) >= cap - 1e-9)
        .expect("at speed before");
    let rest = records
        .iter()
        .rposition(|r| vx(r) == 0.0)
        .expect("at rest after");
    for w in records[last_fast..=rest].windows(2) {
        let step = vx(&w[0]) - vx(&w[1]);
        // The stop ramp: 2 m/s² over the tick's real dt (or the drive's
        // 1 m/s² while the lease still held); never a jump to zero.
        let dt = w[1]["dt"].as_f64().expect("dt");
        assert!(
            (-1e-9..=2.0 * dt + 1e-9).contains(&step),
            "a step of {step}: {} → {}",
            w[0],
            w[1]
        );
    }
    let span = t_of(&records[rest]) - t_of(&records[last_fast]);
    assert!(
        span <= within_s,
        "at rest {span:.3} s after the last tick at speed"
    );
    assert!(records[rest..].iter().all(|r| r["control"] == "idle"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_console_that_stops_sending_or_closes_ramps_the_robot_to_idle() {
    let scratch = Scratch::new("drive-recorded");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf-8")]);
    let (mut telemetry, _) = served.telemetry("").await;
    for close in [false, true] {
        // The console connects first; the deadman's press enters the
        // drive and its messages follow at once (the entry waits one
        // lease, standing).
        let (mut ws, hello) = console(&served).await;
        enter(&served).await;
        let cap = hello["v_max_xy"].as_f64().expect("cap");
        let lease_s = hello["lease_ms"].as_f64().expect("lease") / 1e3;
        let mut seq = 0;
        hold(&mut ws, cap, 800, &mut seq).await;
        // Driving at the cap, in manual.
        let driving = records_until(&mut telemetry, Duration::from_secs(3), |r| {
            vx(r) >= cap - 1e-9
        })
        .await;
        assert_eq!(driving.last().expect("record")["control"], "manual");
        if close {
            ws.close(None).await.expect("close");
        }
        // Silence (or a closed socket): the lease runs out and the stop
        // ramp brings it to rest: 0.3 m/s at 2 m/s² is 0.15 s.
        let records = until_rest(&mut telemetry).await;
        ramped_down(&records, cap, lease_s + 0.15 + 0.1);
        let (_, state) = served.api("GET", "/api/state", None).await;
        assert_eq!(state["control"], "idle");
        assert!(
            state["drive"]["accepted"].as_u64() > Some(10),
            "{}",
            state["drive"]
        );
        drop(ws);
        // The drive is free again for the next round.
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Each drive is on file like a trial, of kind manual, and says it
    // does not replay.
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    let manual: Vec<Value> = loop {
        let found: Vec<Value> = std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".trial.json"))
            .filter_map(|e| serde_json::from_slice(&std::fs::read(e.path()).ok()?).ok())
            .filter(|t: &Value| t["complete"] == true)
            .collect();
        if found.len() >= 2 || std::time::Instant::now() > deadline {
            break found;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(manual.len(), 2, "two drives recorded: {manual:?}");
    for t in &manual {
        assert_eq!(t["kind"], "manual", "{t}");
        let name = t["name"].as_str().expect("name");
        let metadata = crate::support::mcap_trial_metadata(&dir.join(format!("{name}.mcap")));
        assert_eq!(metadata.get("kind").map(String::as_str), Some("manual"));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_second_console_is_refused_and_the_first_keeps_control() {
    let served = Served::start();
    let (mut telemetry, _) = served.telemetry("").await;
    let (mut first, hello) = console(&served).await;
    enter(&served).await;
    let cap = hello["v_max_xy"].as_f64().expect("cap");
    let mut seq = 0;
    hold(&mut first, cap, 300, &mut seq).await;
    let url = format!("ws://{}/ws/drive?token={TOKEN}", served.addr);
    let (mut second, _) = tokio_tungstenite::connect_async(url)
        .await
        .expect("connect");
    let closed = loop {
        match second.next().await {
            Some(Ok(Message::Close(frame))) => break frame.expect("a close frame"),
            Some(Ok(_)) => {}
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(u16::from(closed.code), 1008);
    assert!(
        closed.reason.contains("another console"),
        "{}",
        closed.reason
    );
    // The first still drives.
    hold(&mut first, cap, 300, &mut seq).await;
    let r = records_until(&mut telemetry, Duration::from_secs(3), |r| {
        vx(r) >= cap - 1e-9
    })
    .await;
    assert_eq!(r.last().expect("record")["control"], "manual");
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["drive"]["refused_connections"], 1);
    assert_eq!(state["drive"]["held"], true);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn nan_and_huge_targets_are_refused_counted_and_move_nothing() {
    let served = Served::start();
    let (mut telemetry, _) = served.telemetry("").await;
    let (mut ws, _) = console(&served).await;
    enter(&served).await;
    // Only bad messages, for longer than the lease, at 50 Hz.
    let bad = [
        json!({"vx": 1e9, "vy": 0.0, "wz": 0.0, "seq": 1}),
        json!({"vx": "NaN", "vy": 0.0, "wz": 0.0, "seq": 2}),
        json!({"vx": 0.1, "vy": 0.0, "wz": 9.0, "seq": 3}),
        json!({"vx": 0.1, "vy": 0.0}),
    ];
    let mut answers = Vec::new();
    for b in &bad {
        send(&mut ws, b.clone()).await;
        answers.push(next_json(&mut ws).await.expect("an answer"));
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    ws.send(Message::Text("{not json".into()))
        .await
        .expect("send");
    answers.push(next_json(&mut ws).await.expect("an answer"));
    for (a, field) in answers
        .iter()
        .zip([Some("vx"), None, Some("wz"), None, None])
    {
        assert_eq!(a["type"], "refused", "{a}");
        if let Some(f) = field {
            assert_eq!(a["field"], f, "{a}");
        }
    }
    // No motion at any tick, and the drive ended with its lease.
    let records = records_until(&mut telemetry, Duration::from_secs(3), |r| {
        r["control"] == "idle"
    })
    .await;
    assert!(
        records.iter().all(|r| vx(r) == 0.0 && r["v"][2] == 0.0),
        "a refused message moved the robot"
    );
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["drive"]["refused"], 5, "{}", state["drive"]);
    assert_eq!(state["drive"]["accepted"], 0, "{}", state["drive"]);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_estop_while_driving_is_zero_at_once_and_a_start_is_refused() {
    let served = Served::start();
    let (mut telemetry, _) = served.telemetry("").await;
    enter(&served).await;
    // A start while driving: 409 with the rule; so is a second entry from
    // running (below).
    let (status, err) = served
        .api("POST", "/api/control/start", Some(json!({})))
        .await;
    assert_eq!(status, 409, "{err}");
    assert!(
        err["rule"]
            .as_str()
            .is_some_and(|r| r.contains("manual drive")),
        "{err}"
    );
    let (mut ws, hello) = console(&served).await;
    let cap = hello["v_max_xy"].as_f64().expect("cap");
    let mut seq = 0;
    hold(&mut ws, cap, 600, &mut seq).await;
    records_until(&mut telemetry, Duration::from_secs(3), |r| {
        vx(r) >= cap - 1e-9
    })
    .await;
    let (status, reply) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!(status, 200, "{reply}");
    // The deadman is still held: the e-stop wins anyway, at once.
    hold(&mut ws, cap, 100, &mut seq).await;
    let records = records_until(&mut telemetry, Duration::from_secs(3), |r| {
        r["control"] == "estopped"
    })
    .await;
    let stopped = records.last().expect("record");
    assert!(vx(stopped) == 0.0, "zero at the e-stop's tick: {stopped}");
    let after = records_until(&mut telemetry, Duration::from_secs(3), |r| {
        t_of(r) > t_of(stopped) + 0.1
    })
    .await;
    assert!(
        after
            .iter()
            .all(|r| vx(r) == 0.0 && r["control"] == "estopped"),
        "latched"
    );
    let (status, err) = served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 409, "no drive out of a latch: {err}");
    // From running, manual drive is refused too.
    let n = served.api("GET", "/api/state", None).await.1["estop"]["seq"].clone();
    assert_eq!(
        served
            .api("POST", "/api/control/reset", Some(json!({"estop": n})))
            .await
            .0,
        200
    );
    assert_eq!(
        served
            .api("POST", "/api/control/start", Some(json!({})))
            .await
            .0,
        200
    );
    let (status, err) = served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 409, "{err}");
    assert!(
        err["rule"]
            .as_str()
            .is_some_and(|r| r.contains("idle only")),
        "{err}"
    );
}
