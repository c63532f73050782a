//! `tandem sim`: the log CSV of DESIGN §6, the metrics JSON of DESIGN §7 on
//! stdout, flags over the scenario file, and errors that name the key.

use crate::support::{Csv, Scratch, run, tandem};

fn sim(scratch: &Scratch, args: &[&str]) -> (std::process::Output, std::path::PathBuf) {
    let csv = scratch.path("run.csv");
    let out = run(tandem().arg("sim").args(args).arg("--output").arg(&csv));
    (out, csv)
}

fn metrics(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "tandem sim: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

#[test]
fn arc_without_bap_drops_the_object_and_logs_it() {
    let scratch = Scratch::new("sim-arc-off");
    let (out, csv) = sim(&scratch, &["--scenario", "arc", "--bap", "off"]);
    let m = metrics(&out);
    let keys = [
        "energy_j",
        "detached",
        "detached_at_s",
        "min_chamber_force_n",
        "min_f_m_n",
        "settle_time_s",
        "overshoot_m",
        "final_pose",
        "peak_speed",
        // the human-effort metrics, a new key beside DESIGN §7's
        "effort",
    ];
    for key in keys {
        assert!(m.get(key).is_some(), "missing {key}: {m}");
    }
    assert_eq!(m.as_object().expect("object").len(), keys.len());
    assert_eq!(m["detached"], true);
    let t = m["detached_at_s"].as_f64().expect("a time");
    let log = Csv::read(&csv);
    assert_eq!(log.header.len(), 29, "the authors' 18, Tandem's 11");
    assert_eq!(log.header[0], "time(sec)");
    assert_eq!(log.header[21], "detached");
    assert_eq!(log.rows.len(), 6000, "12 s at 2 ms");
    let detached = log.column("detached");
    let time = log.column("time(sec)");
    let first = detached.iter().position(|d| *d > 0.5).expect("logged");
    // The row after the world's detaching step is the first to carry it.
    assert!((time[first] - t).abs() < 0.0021, "{} vs {t}", time[first]);
    assert!(detached[first..].iter().all(|d| *d > 0.5), "stays dropped");
}

#[test]
fn flags_override_the_scenario_file() {
    let scratch = Scratch::new("sim-flags");
    let file = scratch.path("s.json");
    std::fs::write(
        &file,
        r#"{"duration_s": 5, "sensor_hz": 50, "distance_m": 0.5}"#,
    )
    .expect("write");
    let file = file.to_str().expect("utf-8 path");
    let (out, csv) = sim(
        &scratch,
        &[
            "--scenario",
            "translate",
            "--scenario-file",
            file,
            "--duration",
            "2",
            "--damping",
            "high",
        ],
    );
    let m = metrics(&out);
    assert_eq!(m["detached"], false);
    let log = Csv::read(&csv);
    assert_eq!(log.rows.len(), 1000, "--duration 2 wins over the file's 5");
    assert!(
        log.column("d_factor")
            .iter()
            .all(|z| (z - 1.0).abs() < 1e-12)
    );
    // 50 Hz from the file: the held f_1 changes at most every 10 ticks.
    let f1 = log.column("f_1(N)");
    let changes = f1
        .windows(2)
        .filter(|w| w[0].to_bits() != w[1].to_bits())
        .count();
    assert!(changes > 10 && changes <= 100, "{changes} changes");
}

#[test]
fn bad_scenarios_are_refused_naming_the_key() {
    let scratch = Scratch::new("sim-errors");
    let file = scratch.path("bad.json");
    std::fs::write(&file, r#"{"walk_speed": 2}"#).expect("write");
    let file = file.to_str().expect("utf-8 path");
    let (out, csv) = sim(&scratch, &["--scenario", "arc", "--scenario-file", file]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("walk_speed") && err.contains("bad.json"),
        "{err}"
    );
    assert!(!csv.exists(), "nothing written");
    let (out, _) = sim(&scratch, &["--scenario", "arc", "--sensor-hz", "0"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sensor_hz") && err.contains("> 0"), "{err}");
    let (out, _) = sim(&scratch, &["--scenario", "circle"]);
    assert!(!out.status.success());
}
