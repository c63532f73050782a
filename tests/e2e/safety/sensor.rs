//! Regression tests: sensor.
//!
//! On the go1 backend with the cup at rest, one parseable line
//! with a digit dropped (`116.31` for `1116.31`) gave 417 N for 86 ms and
//! then 1 m/s and 1.4 rad/s. Here the real `tandem serve --backend go1`
//! runs against the stand-in robot (loopback UDP) and the stand-in cup (a
//! pty) at rest; the corrupted line is written right after one of the
//! cup's own lines, so it is the latest sample for about 100 ms. No
//! HighCmd the robot gets, and no telemetry record, may exceed 0.05 m/s
//! or 0.05 rad/s (DESIGN §8).

use std::time::{Duration, Instant};

use serde_json::Value;
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;

use crate::hardware::rig::{Rig, f, records_for, start_running, v_of, walk_velocity};

/// The hostile test's line: the resting `1116.31,1120.29,300.00,1111.81,1115.44`
/// with the first field's leading digit dropped.
const CORRUPTED: &[u8] = b"116.31,1120.29,300.00,1111.81,1115.44\r\n";
/// The velocity goal (m/s and rad/s).
const BOUND: f64 = 0.05;

/// Writes `bytes` just after the cup's next own line.
fn write_after_a_good_line(rig: &Rig, bytes: &[u8]) {
    let before = rig.cup.lines_written();
    let start = Instant::now();
    while rig.cup.lines_written() == before {
        assert!(
            start.elapsed() < Duration::from_secs(2),
            "the cup is silent"
        );
        std::thread::sleep(Duration::from_micros(200));
    }
    assert!(rig.cup.write_raw(bytes).expect("pty"), "written");
}

/// Every HighCmd from packet `from` on, and every record, within the bound.
fn assert_bounded(rig: &Rig, from: usize, records: &[Value]) {
    let cmds = rig.robot.commands();
    assert!(cmds.len() > from + 100, "the robot keeps getting commands");
    for (i, c) in cmds[from..].iter().enumerate() {
        if let Some(v) = walk_velocity(c) {
            assert!(
                v.iter().all(|x| f64::from(x.abs()) <= BOUND),
                "HighCmd {} walks at {v:?}",
                from + i
            );
        }
    }
    for r in records {
        let v = v_of(r);
        assert!(v.iter().all(|x| x.abs() <= BOUND), "telemetry v {v:?}: {r}");
    }
}

fn at_rest() -> Rig {
    Rig::start(FakeGo1Config::default(), FakeMightyConfig::default())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn one_corrupted_line_at_rest_does_not_move_the_robot() {
    let rig = at_rest();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let _ = records_for(&mut ws, Duration::from_millis(300)).await;
    let from = rig.robot.commands().len();
    write_after_a_good_line(&rig, CORRUPTED);
    let records = records_for(&mut ws, Duration::from_millis(1500)).await;
    assert_bounded(&rig, from, &records);
    // The line was seen, rejected (zero held) and the loop went on.
    assert!(
        records.iter().any(|r| r["fault"] == "input_rejected"),
        "no tick held zero for the rejected line"
    );
    let last = records.last().expect("records");
    assert_eq!(last["control"], "running", "{last}");
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    let gate = &state["hardware"]["sensor"]["plausibility"];
    assert!(f(&gate["by_reason"]["range"]) >= 1.0, "{gate}");
    assert!(f(&gate["by_field"]["p3"]) >= 1.0, "{gate}");
    assert_eq!(gate["last"]["field"], "p3", "{gate}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_of_corrupted_lines_halts_like_a_stale_sensor() {
    let rig = at_rest();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let _ = records_for(&mut ws, Duration::from_millis(300)).await;
    let from = rig.robot.commands().len();
    let three = [CORRUPTED, CORRUPTED, CORRUPTED].concat();
    write_after_a_good_line(&rig, &three);
    let records = records_for(&mut ws, Duration::from_millis(800)).await;
    assert_bounded(&rig, from, &records);
    let halt = records
        .iter()
        .find(|r| r["fault"] == "sensor_implausible")
        .expect("three rejections in a row halt the loop");
    assert_eq!(halt["control"], "idle", "{halt}");
    assert!(v_of(halt).iter().all(|x| *x == 0.0), "{halt}");
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    let gate = &state["hardware"]["sensor"]["plausibility"];
    assert!(f(&gate["halts"]) >= 1.0, "{gate}");
    // Not latched: good lines again, and start works.
    start_running(&rig.served).await;
}
