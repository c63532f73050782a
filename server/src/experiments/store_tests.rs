//! Tests of the batch store: results equal direct runs, validation names the
//! run and field, cancel stops the batch.

use std::time::{Duration, Instant};

use super::*;
use crate::experiments::write_run_log;
use tandem_core::sim::ScenarioKind;

fn short(kind: ScenarioKind, duration_s: f64) -> RunSpec {
    RunSpec {
        duration_s: Some(duration_s),
        ..RunSpec::new(kind)
    }
}

fn wait(store: &ExperimentStore, id: &str) -> BatchReport {
    let start = Instant::now();
    loop {
        let r = store.report(id).expect("known");
        if r.status != BatchStatus::Running {
            return r;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "batch never finished"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn results_equal_direct_runs_bit_for_bit() {
    let store = ExperimentStore::new(2).expect("threads");
    let mut specs = Vec::new();
    for k in 0..12 {
        let mut s = short(
            if k % 2 == 0 {
                ScenarioKind::Translate
            } else {
                ScenarioKind::Arc
            },
            2.0,
        );
        s.bap = Some(k % 3 != 0);
        s.sensor_hz = Some([10.0, 50.0, 500.0][k % 3]);
        specs.push(s);
    }
    let id = store.submit(&specs).expect("valid");
    let report = wait(&store, &id);
    assert_eq!(report.status, BatchStatus::Done);
    assert_eq!(
        (report.done, report.total, report.results.len()),
        (12, 12, 12)
    );
    for r in &report.results {
        let (scenario, params) = specs[r.run].resolve().expect("valid");
        let direct = run_scenario(&scenario, params, |_, _| {}).expect("run");
        assert_eq!(r.metrics, direct, "run {}", r.run);
    }
    let (scenario, params) = store.run_inputs(&id, 3).expect("run 3");
    let (csv, metrics) = write_run_log(&scenario, params, Vec::new()).expect("csv");
    assert_eq!(metrics, report.results[3].metrics, "the same run");
    let lines = String::from_utf8(csv).expect("utf8");
    assert!(lines.starts_with("time(sec),v_x(m/s)"));
    assert_eq!(
        lines.lines().count(),
        1 + 1000,
        "2 s at 2 ms plus the header"
    );
}

#[test]
fn an_invalid_run_names_its_index_and_field_and_queues_nothing() {
    let store = ExperimentStore::new(1).expect("threads");
    let mut bad = short(ScenarioKind::Arc, 1.0);
    bad.params.k1 = Some(-3.0);
    let err = store
        .submit(&[short(ScenarioKind::Arc, 1.0), bad])
        .expect_err("invalid");
    assert_eq!(
        err,
        BatchError::Run {
            run: 1,
            field: "params.k1".into(),
            rule: "must be finite and > 0"
        }
    );
    assert!(store.report("e1").is_none(), "nothing stored");
    assert!(matches!(store.submit(&[]), Err(BatchError::Batch { .. })));
    let too_many = vec![short(ScenarioKind::Arc, 1.0); MAX_RUNS_PER_BATCH + 1];
    assert!(matches!(
        store.submit(&too_many),
        Err(BatchError::Batch { .. })
    ));
}

#[test]
fn cancel_stops_further_runs() {
    let store = ExperimentStore::new(1).expect("threads");
    let specs = vec![short(ScenarioKind::Translate, 120.0); 200];
    let id = store.submit(&specs).expect("valid");
    assert!(store.cancel(&id));
    let report = wait(&store, &id);
    assert_eq!(report.status, BatchStatus::Cancelled);
    // At most the run in flight finishes after the cancel.
    std::thread::sleep(Duration::from_millis(200));
    let later = store.report(&id).expect("known");
    assert!(later.done <= 2, "{} runs done after cancel", later.done);
    assert!(!store.cancel("e999") && store.report("nope").is_none());
}
