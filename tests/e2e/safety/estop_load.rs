//! Regression test: the e-stop waited behind streaming. With 200
//! full-rate telemetry readers, 50 Foxglove clients subscribed to every
//! channel and a manual driver at 50 Hz on the same two cores, the e-stop
//! shared the async workers with every stream: on a 2-core machine, this
//! test's load (debug builds, readers taking every message) put the REST
//! e-stop's round trip at 43 / 411 / 411 ms (p50 / p99 / max) and the
//! Foxglove one at 137 / 419 / 419 ms. The streams now run on workers of
//! their own at a lower priority; the e-stop's path stays within
//! p99 < 50 ms and max < 250 ms through both doors.

use std::process::Command;

use serde_json::Value;

use crate::support::{heavy, run, tandem};

#[test]
fn the_estop_answers_within_its_bounds_under_streaming_load() {
    let _heavy = heavy();
    // The load and the timers are this build's bench; the server under
    // test is `tandem()` (another build with TANDEM_E2E_BIN).
    let server = tandem();
    let out = run(Command::new(env!("CARGO_BIN_EXE_tandem"))
        .args(["bench", "estop", "--readers", "200", "--foxglove", "50"])
        .args([
            "--drive-hz",
            "50",
            "--count-only",
            "--tries",
            "60",
            "--pause-ms",
            "20",
        ])
        .arg("--json")
        .arg("--bin")
        .arg(server.get_program()));
    assert!(
        out.status.success(),
        "bench estop: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let phases: Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    let loaded = phases
        .as_array()
        .and_then(|p| p.iter().find(|p| p["phase"] == "loaded"))
        .expect("a loaded phase");
    // The load was there: every client in, the readers reading, the
    // driver sending.
    assert_eq!(loaded["readers_open"], 200, "{loaded}");
    assert_eq!(loaded["foxglove_open"], 50, "{loaded}");
    assert!(loaded["reader_mb_per_s"].as_f64() > Some(5.0), "{loaded}");
    assert!(loaded["drive_sent"].as_u64() > Some(20), "{loaded}");
    for door in ["rest", "foxglove"] {
        assert_eq!(
            loaded[format!("{door}_answered")],
            loaded["tries"],
            "every {door} e-stop answered: {loaded}"
        );
        let ms = &loaded[format!("{door}_ms")];
        let (p99, max) = (ms["p99"].as_f64(), ms["max"].as_f64());
        assert!(p99 < Some(50.0), "{door} e-stop p99 {p99:?} ms: {loaded}");
        assert!(max < Some(250.0), "{door} e-stop max {max:?} ms: {loaded}");
    }
}
