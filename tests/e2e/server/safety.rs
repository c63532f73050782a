//! E-stop, SIGTERM and the panic fail-safe.

use super::*;
use crate::support::ws::{records_to_close, trailing_zero_velocity};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn estop_gives_zero_velocity_in_the_very_next_record() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!((status, body["control"].clone()), (200, json!("running")));
    let pull = keep_pulling(&served, 30.0);
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["v"][0].as_f64().is_some_and(|v| v > 0.05)
    })
    .await;
    let (status, body) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!((status, body["control"].clone()), (200, json!("estopped")));
    let records = records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "estopped"
    })
    .await;
    let stopped = records.last().expect("the e-stop record");
    assert_eq!(stopped["v"], json!([0.0, 0.0, 0.0]), "{stopped}");
    if let Some(before) = records.iter().rev().nth(1) {
        assert_eq!(before["control"], "running");
        assert!(
            before["v"][0].as_f64().expect("v") > 0.0,
            "moving right before: {before}"
        );
        assert!(
            (t_of(stopped) - t_of(before) - DT).abs() < 1e-9,
            "consecutive ticks"
        );
    }
    let later = records_until(&mut ws, Duration::from_secs(2), |r| {
        t_of(r) > t_of(stopped) + 0.1
    })
    .await;
    assert!(
        later
            .iter()
            .all(|r| r["v"] == json!([0.0, 0.0, 0.0]) && r["control"] == "estopped"),
        "latched"
    );
    let (status, _) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "start is refused until reset");
    pull.abort();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_commands_zero_for_10_ticks_then_exits_0() {
    let mut served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    served.api("POST", "/api/control/start", None).await;
    let pull = keep_pulling(&served, 30.0);
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["v"][0].as_f64().is_some_and(|v| v > 0.05)
    })
    .await;
    pull.abort();
    served.sigterm();
    let tail = records_to_close(&mut ws).await;
    let status = served
        .wait_exit(Duration::from_secs(5))
        .expect("exits within 5 s");
    assert!(status.success(), "exit status {status:?}");
    let zeros = trailing_zero_velocity(&tail);
    assert!(
        zeros >= 10,
        "at least 10 zero-velocity ticks at the end, got {zeros}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panic_commands_zero_before_the_process_dies() {
    let mut served =
        Served::spawn(serve_command("127.0.0.1:0").env("TANDEM_TEST_PANIC_AFTER_MS", "1500"));
    let (mut ws, _) = served.telemetry("").await;
    served.api("POST", "/api/control/start", None).await;
    let pull = keep_pulling(&served, 30.0);
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["v"][0].as_f64().is_some_and(|v| v > 0.05)
    })
    .await;
    let tail = records_to_close(&mut ws).await;
    pull.abort();
    let status = served
        .wait_exit(Duration::from_secs(5))
        .expect("dies within 5 s");
    assert_eq!(status.code(), Some(101), "{status:?}");
    assert!(
        tail.iter()
            .any(|r| r["v"][0].as_f64().is_some_and(|v| v > 0.05)),
        "it was moving"
    );
    let zeros = trailing_zero_velocity(&tail);
    assert!(
        zeros >= 10,
        "zero velocity before death, got {zeros} zero ticks at the end"
    );
}
