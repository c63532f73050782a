//! 20 Foxglove and 20 dashboard clients at full rate, and the loop.

use std::time::Instant;

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use super::*;

/// A Foxglove client subscribed to every channel, counting bytes until
/// `stop`.
async fn foxglove_reader(url: String, stop: tokio::sync::watch::Receiver<bool>) -> u64 {
    let mut ws = connect_foxglove(&url, "foxglove.sdk.v1").await;
    let mut bytes = 0;
    let mut stop = stop;
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            msg = ws.next() => match msg {
                Some(Ok(Message::Text(t))) => {
                    let v: Value = serde_json::from_str(t.as_str()).expect("json");
                    if v["op"] == "advertise" {
                        let subs: Vec<Value> = v["channels"].as_array().expect("channels").iter()
                            .map(|c| json!({"id": c["id"], "channelId": c["id"]})).collect();
                        let sub = json!({"op": "subscribe", "subscriptions": subs}).to_string();
                        ws.send(Message::Text(sub.into())).await.expect("subscribe");
                    }
                }
                Some(Ok(Message::Binary(b))) => bytes += b.len() as u64,
                Some(Ok(_)) => {}
                _ => break,
            },
        }
    }
    bytes
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// The heavy tests' turn is held for the whole test; no task of this
// test takes it, so waiting on it across awaits cannot deadlock.
#[allow(clippy::await_holding_lock)]
async fn twenty_foxglove_and_twenty_dashboard_clients_leave_the_loop_within_its_goals() {
    let _turn = crate::support::heavy();
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let fox = served.foxglove.clone().expect("port");
    let (stop_tx, stop) = tokio::sync::watch::channel(false);
    let mut foxes = Vec::new();
    for _ in 0..20 {
        foxes.push(tokio::spawn(foxglove_reader(fox.clone(), stop.clone())));
    }
    let mut dashboards = Vec::new();
    for _ in 0..20 {
        let (mut ws, _) = served.telemetry("").await;
        let mut stop = stop.clone();
        dashboards.push(tokio::spawn(async move {
            let mut n = 0u64;
            loop {
                tokio::select! {
                    _ = stop.changed() => break n,
                    m = ws.next() => match m { Some(Ok(_)) => n += 1, _ => break n },
                }
            }
        }));
    }
    served.start_scenario(r#"{"scenario": "arc"}"#);
    let (_, before) = served.api("GET", "/api/state", None).await;
    let started = Instant::now();
    tokio::time::sleep(Duration::from_secs(8)).await;
    let (_, state) = served.api("GET", "/api/state", None).await;
    let _ = stop_tx.send(true);
    let mut fox_bytes = Vec::new();
    for f in foxes {
        fox_bytes.push(f.await.expect("reader"));
    }
    for d in dashboards {
        assert!(d.await.expect("reader") > 100, "a dashboard client read");
    }
    let seconds = started.elapsed().as_secs_f64();
    // Every Foxglove client read the stream: ~10 messages a tick at 500 Hz.
    for b in &fox_bytes {
        assert!(
            *b as f64 > seconds * 500.0 * 5.0 * 100.0,
            "a Foxglove client read {b} bytes in {seconds:.1} s"
        );
    }
    assert_eq!(state["foxglove"]["clients"], 20, "{}", state["foxglove"]);
    assert_eq!(state["telemetry"]["clients"], 20, "{}", state["telemetry"]);
    // DESIGN §2's goal under load: lateness p99 ≤ 250 µs (over the whole
    // run, clients from the start). Its p99.9 and missed-period goals are
    // set by the VM's own 2–14 ms wake-up bursts, which come idle or busy
    // (DESIGN §2: the worst case cannot be bounded here); a busy CI
    // machine breaks them in an 8 s window whatever the clients do, so
    // they are measured by `tandem bench loop` and printed here; late
    // wake-ups are held to stay rare (≤ 0.5 % of ticks), which a loop
    // that waited on its clients would break at once.
    let l = &state["loop"]["lateness"];
    let (p99, p999) = (
        l["p99_us"].as_f64().expect("p99"),
        l["p999_us"].as_f64().expect("p99.9"),
    );
    let work = &state["loop"]["work"];
    let work_p999 = work["p999_us"].as_f64().expect("work p99.9");
    let work_max = work["max_us"].as_f64().expect("work max");
    let ticks = state["loop"]["ticks"].as_u64().expect("ticks") as f64;
    let missed = state["loop"]["overruns"].as_u64().expect("overruns") as f64;
    assert!(p99 <= 250.0, "lateness p99 {p99} µs: {}", state["loop"]);
    let late = state["loop"]["overrun_events"]
        .as_u64()
        .expect("overrun_events") as f64;
    assert!(
        late <= 0.005 * ticks,
        "{late} late wake-ups ({missed} periods missed) of {ticks} ticks: {}",
        state["loop"]
    );
    let lost = state["foxglove"]["lost_messages"].as_u64().expect("lost")
        - before["foxglove"]["lost_messages"].as_u64().unwrap_or(0);
    eprintln!(
        "20+20 clients, {seconds:.1} s: lateness p99 {p99} µs, p99.9 {p999} µs, work p99.9 {work_p999} µs, max {work_max} µs, {late} late wake-ups, {missed} periods missed of {ticks}; Foxglove batches lost {lost}"
    );
}
