//! No start into a preload: in the dashboard's sim a translate launched a
//! few seconds before Start had the object carrying 150 N by then, and the
//! command reached v_max 86 ms after Start, then swung back toward the
//! person. Now the start is refused (409 naming the rule and the measured
//! force) and the robot stays still.

use std::time::Duration;

use serde_json::{Value, json};

use crate::support::served::Served;
use crate::support::ws::{records_for, records_until};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_start_under_a_walking_persons_pull_is_refused_and_nothing_moves() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("&rate=100").await;
    // Launch: the scripted person walks off while the controller is idle.
    let (status, body) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "translate", "start_delay_s": 0.0, "move_time_s": 3.0})),
        )
        .await;
    assert_eq!(status, 200, "{body}");
    let force = |r: &Value| {
        let u = &r["u_h"];
        u[0].as_f64()
            .unwrap_or(0.0)
            .hypot(u[1].as_f64().unwrap_or(0.0))
    };
    records_until(&mut ws, Duration::from_secs(10), |r| force(r) > 50.0).await;

    let (status, err) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "a start into the pull: {err}");
    let rule = err["rule"].as_str().unwrap_or_default();
    assert!(rule.contains("control.start_max_force_n"), "{err}");
    let message = err["error"].as_str().unwrap_or_default();
    assert!(message.contains("the measured force is"), "{err}");
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "idle", "{state}");
    // Nothing moves: every command after the refusal is zero.
    let after = records_for(&mut ws, Duration::from_millis(400)).await;
    assert!(!after.is_empty());
    for r in &after {
        assert_ne!(r["control"], "running", "{r}");
        let v = r["v"].as_array().expect("v");
        assert!(
            v.iter().all(|x| x.as_f64() == Some(0.0)),
            "a command after the refusal: {r}"
        );
    }
}
