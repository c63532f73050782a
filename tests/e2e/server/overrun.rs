//! The overrun alarm (docs/server.md, "Faults"): a tick that woke
//! whole periods late reports `fault: "overrun"`. The server is stopped
//! (SIGSTOP) for 100 ms, so its control thread's next wake-up skips about
//! 50 periods; on the old code that tick's fault was `null`.

use std::process::Command;

use super::*;

fn signal(served: &Served, sig: &str) {
    let status = Command::new("kill")
        .args([sig, &served.child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success(), "kill {sig}");
}

fn seq_of(r: &Value) -> u64 {
    r["seq"].as_u64().expect("seq")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_tick_that_skipped_periods_raises_the_overrun_alarm() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    records_until(&mut ws, Duration::from_secs(5), |r| seq_of(r) > 50).await;
    signal(&served, "-STOP");
    std::thread::sleep(Duration::from_millis(100));
    signal(&served, "-CONT");
    let records = records_until(&mut ws, Duration::from_secs(5), |r| r["fault"] == "overrun").await;
    let alarm = records.last().expect("the overrun record");
    assert_eq!(alarm["control"], "idle", "overrun continues: {alarm}");
    if let Some(before) = records.iter().rev().nth(1) {
        assert!(
            seq_of(alarm) >= seq_of(before) + 2,
            "the skipped periods are missing from the stream: {before} then {alarm}"
        );
    }
    // The loop's statistics count them too (published every 0.25 s).
    let deadline = std::time::Instant::now() + Duration::from_secs(3);
    loop {
        let (status, state) = served.api("GET", "/api/state", None).await;
        assert_eq!(status, 200);
        if state["loop"]["overruns"].as_u64().expect("overruns") >= 1 {
            break;
        }
        assert!(std::time::Instant::now() < deadline, "{state}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}
