//! `tandem population`: every row of its table is `tandem sim` of that
//! person bit for bit, the table does not depend on the worker count, the
//! summary counts what the table holds, and a bad spec names the field.

use serde_json::Value;

use crate::support::{Scratch, run, tandem};

/// A short-run population that varies everything the spec can draw.
const SPEC: &str = r#"{"scenario": "arc", "seed": 11,
    "scenario_overrides": {"duration_s": 6, "start_delay_s": 0.5},
    "draws": {
        "person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 60}},
        "person_damping_ns_per_m": {"normal": {"mean": 6, "sd": 2, "lo": 1}},
        "lever_m": {"uniform": {"lo": 0.45, "hi": 0.8}},
        "move_time_s": {"uniform": {"lo": 2, "hi": 4}},
        "angle_deg": {"choice": [60, 90, 120]},
        "robot_lag_s": {"uniform": {"lo": 0.05, "hi": 0.2}},
        "sensor_hz": {"choice": [10, 500]}}}"#;

/// Every leaf of a metrics object, nested keys dotted (the table's names).
fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_owned()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        Value::Object(m) => m.iter().for_each(|(k, v)| flatten(&key(k), v, out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, v)| flatten(&key(&i.to_string()), v, out)),
        leaf => out.push((prefix.to_owned(), leaf.clone())),
    }
}

fn population(scratch: &Scratch, name: &str, args: &[&str]) -> (Value, String) {
    let spec = scratch.path("pop.json");
    std::fs::write(&spec, SPEC).expect("write spec");
    population_of(&spec, &scratch.path(name), args)
}

/// `tandem population --spec SPEC ARGS --json --output TABLE`: the summary
/// and the table.
fn population_of(
    spec: &std::path::Path,
    table: &std::path::Path,
    args: &[&str],
) -> (Value, String) {
    let out = run(tandem()
        .arg("population")
        .arg("--spec")
        .arg(spec)
        .args(args)
        .arg("--json")
        .arg("--output")
        .arg(table));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = serde_json::from_slice(&out.stdout).expect("summary JSON");
    (summary, std::fs::read_to_string(table).expect("table"))
}

#[test]
fn every_row_is_tandem_sim_of_that_person_and_workers_change_nothing() {
    let scratch = Scratch::new("population-cli");
    let (summary, csv) = population(&scratch, "t2.csv", &["--n", "12", "--workers", "2"]);
    let (summary1, csv1) = population(&scratch, "t1.csv", &["--n", "12", "--workers", "1"]);
    assert_eq!(csv, csv1, "the table does not depend on the worker count");
    assert_eq!(summary, summary1);
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12);
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let detached = rows.iter().filter(|r| r[col("detached")] == "true").count();
    assert_eq!(summary["n"], 12);
    assert_eq!(summary["detached"].as_u64(), Some(detached as u64));
    let ci = summary["detachment_ci95"].as_array().expect("interval");
    let rate = summary["detachment_rate"].as_f64().expect("rate");
    assert!(
        ci[0].as_f64() <= Some(rate) && Some(rate) <= ci[1].as_f64(),
        "{summary}"
    );

    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[col("person")], k.to_string());
        // The person's drawn values as a scenario file: shortest exact
        // decimals, so they parse back to the very f64s.
        let mut file = serde_json::json!({"duration_s": 6, "start_delay_s": 0.5});
        for key in [
            "person_stiffness_n_per_m",
            "person_damping_ns_per_m",
            "lever_m",
            "move_time_s",
            "angle_deg",
            "robot_lag_s",
            "sensor_hz",
        ] {
            let x: f64 = row[col(key)].parse().expect("a number");
            file[key] = x.into();
        }
        let file_path = scratch.path("person.json");
        std::fs::write(&file_path, file.to_string()).expect("write");
        let out = run(tandem()
            .args(["sim", "--scenario", "arc", "--scenario-file"])
            .arg(&file_path)
            .arg("--output")
            .arg(scratch.path("run.csv")));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let metrics: Value = serde_json::from_slice(&out.stdout).expect("metrics");
        let mut leaves = Vec::new();
        flatten("", &metrics, &mut leaves);
        for (name, value) in leaves {
            let cell = row[col(&name)];
            match value {
                Value::Null => assert_eq!(cell, "", "person {k} {name}"),
                Value::Bool(b) => assert_eq!(cell, b.to_string(), "person {k} {name}"),
                Value::Number(x) => assert_eq!(
                    cell.parse::<f64>().map(f64::to_bits).ok(),
                    x.as_f64().map(f64::to_bits),
                    "person {k} {name}: table {cell} vs sim {x}"
                ),
                other => panic!("{name}: {other}"),
            }
        }
    }
    // A prefix: the first 5 of 12 are the 5 of 5.
    let (_, csv5) = population(&scratch, "t5.csv", &["--n", "5"]);
    assert!(csv.starts_with(&csv5));
}

#[test]
fn a_bad_spec_names_the_field_and_the_rule() {
    let scratch = Scratch::new("population-bad");
    let spec = scratch.path("pop.json");
    std::fs::write(&spec, SPEC.replace(r#""lo": 0.45"#, r#""lo": -0.45"#)).expect("write");
    let out = run(tandem()
        .arg("population")
        .arg("--spec")
        .arg(&spec)
        .args(["--n", "3"]));
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("draws.lever_m.uniform.lo") && err.contains("> 0"),
        "{err}"
    );
    std::fs::write(&spec, SPEC.replace("\"lever_m\"", "\"lever\"")).expect("write");
    let out = run(tandem()
        .arg("population")
        .arg("--spec")
        .arg(&spec)
        .args(["--n", "3"]));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("unknown field `lever`"),
        "{err}"
    );
}

/// docs/experiments.md's stiff-cup population spec (`damped_end`, 10 Hz,
/// lag 0.12 s) runs as the docs say, with the predictive BAP's constants:
/// its people at 10 Hz and 0.12 s of lag, their draws in the grid population's ranges.
#[test]
fn the_stiff_cup_population_of_the_docs_runs_with_the_predictive_bap() {
    let scratch = Scratch::new("population-stiff-cup");
    let spec = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs")
        .join("data")
        .join("stiff_cup_population.json");
    let params = scratch.path("pred.json");
    std::fs::write(
        &params,
        r#"{"bap_mode": "predictive", "s_hat": 553, "b_hat": 550.7, "tau_hat": 0.12}"#,
    )
    .expect("write");
    let params = params.to_str().expect("utf-8");
    let (summary, csv) = population_of(
        &spec,
        &scratch.path("t.csv"),
        &["--n", "6", "--bap", "on", "--params", params],
    );
    assert_eq!(summary["n"], 6, "{summary}");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    for line in lines {
        let r: Vec<&str> = line.split(',').collect();
        let num = |name: &str| r[col(name)].parse::<f64>().expect(name);
        assert_eq!(num("sensor_hz").to_bits(), 10.0_f64.to_bits(), "{line}");
        assert_eq!(num("robot_lag_s").to_bits(), 0.12_f64.to_bits(), "{line}");
        assert!(
            (100.0..=250.0).contains(&num("person_stiffness_n_per_m")),
            "{line}"
        );
        assert!((3.0..=8.0).contains(&num("move_time_s")), "{line}");
    }
}
