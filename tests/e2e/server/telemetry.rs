//! The WebSocket stream: rate, grid, patch latency, a scripted person.

use std::time::Instant;

use futures_util::StreamExt;
use tokio_tungstenite::tungstenite::Message;

use super::*;

/// Sends the PATCH when the client has just seen grid time T and returns
/// how far past T (s) the first record carrying the change lies.
async fn patch_delay(
    served: &Served,
    ws: &mut Ws,
    patch: Value,
    shows: impl Fn(&Value) -> bool,
) -> f64 {
    // Catch up: read until nothing more is waiting, so t_seen is current.
    let mut t_seen = t_of(
        records_until(ws, Duration::from_secs(5), |_| true)
            .await
            .last()
            .expect("a record"),
    );
    while let Ok(Some(Ok(Message::Text(text)))) =
        tokio::time::timeout(Duration::from_millis(1), ws.next()).await
    {
        let msg: Value = serde_json::from_str(text.as_str()).expect("json");
        if let Some(last) = msg["records"].as_array().and_then(|r| r.last()) {
            t_seen = t_of(last);
        }
    }
    let (status, body) = served.api("PATCH", "/api/params", Some(patch)).await;
    assert_eq!(status, 200, "{body}");
    let after = records_until(ws, Duration::from_secs(5), shows).await;
    t_of(after.last().expect("the change")) - t_seen
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn telemetry_delivers_every_tick_on_the_2ms_grid() {
    let served = Served::start();
    let (mut ws, hello) = served.telemetry("").await;
    assert_eq!(hello["schema_version"], 1);
    assert_eq!(hello["backend"], "sim");
    assert_eq!(hello["params"]["f_min"], -48.0);
    let loop_counts = || async {
        let state = served.api("GET", "/api/state", None).await.1;
        let count = |key: &str| {
            state["loop"][key]
                .as_u64()
                .unwrap_or_else(|| panic!("loop.{key}"))
        };
        (count("overruns"), count("overrun_events"))
    };
    let (skipped_before, late_before) = loop_counts().await;
    let start = Instant::now();
    let mut ts = Vec::new();
    while start.elapsed() < Duration::from_secs(3) {
        let msg = next_json(&mut ws).await.expect("message");
        if msg["type"] == "telemetry" {
            let records = msg["records"].as_array().expect("records");
            assert!(
                !records.is_empty() && records.len() <= 10,
                "≤ 20 ms of ticks per message"
            );
            let first = &records[0];
            for key in [
                "v",
                "u_h",
                "f",
                "f_m",
                "W",
                "dW_dfm",
                "F_v",
                "zeta",
                "power",
                "energy",
                "pose",
                "detached",
                "barrier_violated",
                "control",
                "robot_link",
                "sensor_link",
            ] {
                assert!(first.get(key).is_some(), "record lacks {key}: {first}");
            }
            ts.extend(records.iter().map(t_of));
        }
    }
    let span = ts.last().expect("records") - ts[0];
    assert!(span > 2.8, "records cover the 3 s: {span}");
    // A grid point with no record is either a period the loop skipped (it
    // woke a whole period late on a stalled VM: no tick ran, the server
    // counts it in loop.overruns) or a lost record. Only losses count
    // against delivery; how often the VM stalls is not this test's to judge.
    let (skipped_after, late_after) = loop_counts().await;
    let (skipped, late_wakes) = (skipped_after - skipped_before, late_after - late_before);
    let mut missing = 0_u64;
    let mut gaps = 0_u64;
    for w in ts.windows(2) {
        let gap = (w[1] - w[0]) / DT;
        assert!(w[1] > w[0], "t strictly increasing: {} then {}", w[0], w[1]);
        assert!(
            (gap - gap.round()).abs() < 1e-6,
            "t on the 2 ms grid: {} then {}",
            w[0],
            w[1]
        );
        if gap.round() > 1.0 {
            gaps += 1;
            missing += gap.round() as u64 - 1;
        }
    }
    let ticks = ts.len() as u64 + missing - skipped.min(missing);
    let lost = missing.saturating_sub(skipped);
    assert!(
        lost as f64 <= 0.02 * ticks as f64,
        "{lost} of {ticks} ticks run never arrived ({missing} grid points \
         without a record, {skipped} periods skipped by the loop)"
    );
    // Each gap is one late wake-up (skipping ≥ 1 period) or a loss.
    assert!(
        gaps as f64 <= late_wakes as f64 + 0.02 * ticks as f64,
        "{gaps} gaps in t, but the loop woke late only {late_wakes} times"
    );
    // Decimation.
    let (mut slow, hello) = served.telemetry("&rate=50").await;
    assert_eq!(hello["decimate_every"], 10);
    let msg = next_json(&mut slow).await.expect("message");
    for r in msg["records"].as_array().expect("records") {
        assert_eq!(r["seq"].as_u64().expect("seq") % 10, 0);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn patch_of_bap_or_damping_mode_is_in_telemetry_within_20ms() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    let d_bap = patch_delay(&served, &mut ws, json!({"bap": false}), |r| {
        r["bap"] == false
    })
    .await;
    let d_mode = patch_delay(&served, &mut ws, json!({"damping_mode": "high"}), |r| {
        r["damping_mode"] == "high"
    })
    .await;
    let d_back = patch_delay(&served, &mut ws, json!({"bap": true}), |r| r["bap"] == true).await;
    for (what, d) in [
        ("bap off", d_bap),
        ("damping high", d_mode),
        ("bap on", d_back),
    ] {
        assert!(
            d <= 0.020 + 1e-9,
            "{what}: visible {:.1} ms after the tick seen before the PATCH",
            d * 1e3
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_scripted_scenario_leads_the_robot() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("&rate=50").await;
    let (status, body) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "translate", "start_delay_s": 0.0, "move_time_s": 2.0})),
        )
        .await;
    assert_eq!(
        (status, body["person"].clone()),
        (200, json!("translate")),
        "{body}"
    );
    assert_eq!(served.api("POST", "/api/control/start", None).await.0, 200);
    let seen = records_until(&mut ws, Duration::from_secs(5), |r| {
        r["robot_pose"][0].as_f64().is_some_and(|x| x > 0.2)
    })
    .await;
    assert!(seen.iter().all(|r| r["detached"] == false));
    let (status, err) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "arc", "move_time_s": -1.0})),
        )
        .await;
    assert_eq!((status, err["field"].clone()), (422, json!("move_time_s")));
}
