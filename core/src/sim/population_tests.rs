use super::*;
use crate::sim::metrics::MetricsAccumulator;
use crate::sim::population_table::{
    Column, Spread, summarize, table, wilson_ci95, write_table_csv,
};
use crate::sim::{Scenario, run_scenario};

fn spec(json: &str) -> PopulationSpec {
    serde_json::from_str(json).expect("valid spec JSON")
}

const WIDE: &str = r#"{"scenario": "arc", "seed": 42,
    "scenario_overrides": {"duration_s": 1.0},
    "draws": {
        "person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 80}},
        "person_damping_ns_per_m": {"normal": {"mean": 6, "sd": 3, "lo": 1}},
        "lever_m": {"uniform": {"lo": 0.4, "hi": 0.8}},
        "move_time_s": {"choice": [2, 3, 4]},
        "angle_deg": {"fixed": 60},
        "robot_lag_s": {"normal": {"mean": 0.05, "sd": 0.1}},
        "sensor_hz": {"choice": [10, 500]}}}"#;

fn people(json: &str, n: usize) -> Vec<Person> {
    expand(&spec(json), n, &ParamsPatch::default(), None).expect("valid")
}

#[test]
fn the_same_seed_draws_the_same_people_and_another_seed_others() {
    let a = people(WIDE, 50);
    assert_eq!(a, people(WIDE, 50));
    let other = people(&WIDE.replace("42", "43"), 50);
    assert_ne!(
        a.iter().map(|p| p.draws.lever_m).collect::<Vec<_>>(),
        other.iter().map(|p| p.draws.lever_m).collect::<Vec<_>>()
    );
}

#[test]
fn person_k_does_not_depend_on_n_nor_on_the_other_fields_drawn() {
    let big = people(WIDE, 200);
    assert_eq!(
        people(WIDE, 7)[..],
        big[..7],
        "a prefix of a larger population"
    );
    // Drop the stiffness draw: the lever draws stay what they were.
    let fewer = WIDE.replace(
        r#""person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 80}},"#,
        "",
    );
    let fewer = people(&fewer, 200);
    assert!(
        fewer
            .iter()
            .zip(&big)
            .all(|(a, b)| a.draws.lever_m == b.draws.lever_m)
    );
    assert!(
        fewer
            .iter()
            .all(|p| p.draws.person_stiffness_n_per_m == 20.0)
    );
}

#[test]
fn draws_keep_to_their_distributions_and_envelopes() {
    let all = people(WIDE, 2000);
    let mean = |f: fn(&PersonDraws) -> f64| all.iter().map(|p| f(&p.draws)).sum::<f64>() / 2000.0;
    for p in &all {
        let d = p.draws;
        assert!((10.0..80.0).contains(&d.person_stiffness_n_per_m), "{d:?}");
        assert!(d.person_damping_ns_per_m >= 1.0);
        assert!((0.4..0.8).contains(&d.lever_m));
        assert!([2.0, 3.0, 4.0].contains(&d.move_time_s));
        assert_eq!(d.angle_deg, 60.0);
        assert!(d.robot_lag_s >= 0.0, "truncated to the lag's envelope");
        assert!([10.0, 500.0].contains(&d.sensor_hz));
        assert_eq!(d.distance_m, 1.0, "not drawn: the scenario's value");
        let run = p.spec.resolve().expect("every run resolves");
        assert_eq!(run.0.lever_m, d.lever_m);
        assert_eq!(run.0.duration_s, 1.0, "scenario_overrides under the draws");
    }
    assert!((mean(|d| d.lever_m) - 0.6).abs() < 0.01);
    // Log-uniform: the median is the geometric mean √(10·80) ≈ 28.3.
    let below = all
        .iter()
        .filter(|p| p.draws.person_stiffness_n_per_m < 800f64.sqrt())
        .count();
    assert!((900..1100).contains(&below), "{below}");
    let fast = all.iter().filter(|p| p.draws.sensor_hz == 500.0).count();
    assert!((900..1100).contains(&fast), "{fast}");
    // An untruncated normal of mean 6, sd 3 cut at 1: mean ≈ 6.3.
    assert!((mean(|d| d.person_damping_ns_per_m) - 6.3).abs() < 0.2);
}

#[test]
fn params_and_bap_reach_every_run() {
    let patch: ParamsPatch = serde_json::from_str(r#"{"f0": 30}"#).expect("patch");
    let all = expand(&spec(WIDE), 3, &patch, Some(false)).expect("valid");
    for p in all {
        let (_, params) = p.spec.resolve().expect("valid");
        assert_eq!((params.f0, params.bap), (30.0, false));
    }
}

#[test]
fn errors_name_the_field_and_the_rule() {
    let bad = |draws: &str, n: usize| {
        let json = format!(r#"{{"scenario": "translate", "seed": 1, "draws": {{{draws}}}}}"#);
        expand(&spec(&json), n, &ParamsPatch::default(), None).expect_err("invalid")
    };
    let e = bad(r#""lever_m": {"uniform": {"lo": -1, "hi": 1}}"#, 5);
    assert_eq!(e.field, "draws.lever_m.uniform.lo");
    assert!(e.rule.contains("> 0"), "{e}");
    assert_eq!(
        bad(r#""lever_m": {"uniform": {"lo": 1, "hi": 0.5}}"#, 5).field,
        "draws.lever_m.uniform.hi"
    );
    assert_eq!(
        bad(
            r#""sensor_hz": {"log_uniform": {"lo": 10, "hi": 20000}}"#,
            5
        )
        .field,
        "draws.sensor_hz.log_uniform.hi"
    );
    assert_eq!(
        bad(r#""move_time_s": {"normal": {"mean": 3, "sd": 0}}"#, 5).field,
        "draws.move_time_s.normal.sd"
    );
    assert_eq!(
        bad(r#""robot_lag_s": {"normal": {"mean": -5, "sd": 0.1}}"#, 5).field,
        "draws.robot_lag_s.normal",
        "no mass inside the envelope"
    );
    assert_eq!(
        bad(r#""person_damping_ns_per_m": {"choice": [3, -1]}"#, 5).field,
        "draws.person_damping_ns_per_m.choice[1]"
    );
    assert_eq!(
        bad(r#""lever_m": {"choice": []}"#, 5).field,
        "draws.lever_m.choice"
    );
    assert_eq!(bad(r#""distance_m": {"fixed": 1}"#, 0).field, "n");
    let e = expand(
        &spec(r#"{"scenario": "arc", "seed": 1, "scenario_overrides": {"duration_s": -1}}"#),
        1,
        &ParamsPatch::default(),
        None,
    )
    .expect_err("invalid");
    assert_eq!(e.field, "scenario_overrides.duration_s");
    for json in [
        r#"{"scenario": "arc"}"#,
        r#"{"scenario": "arc", "seed": 1, "draws": {"mass": {"fixed": 1}}}"#,
        r#"{"scenario": "arc", "seed": 1, "draws": {"lever_m": {"gamma": {"k": 1}}}}"#,
        r#"{"scenario": "arc", "seed": 1, "draws": {"lever_m": {"uniform": {"lo": 1, "hi": 2, "x": 3}}}}"#,
    ] {
        assert!(
            serde_json::from_str::<PopulationSpec>(json).is_err(),
            "{json}"
        );
    }
}

#[test]
fn wilson_interval_and_spread_by_hand() {
    let [lo, hi] = wilson_ci95(0, 10);
    assert_eq!(lo, 0.0);
    assert!((hi - 0.277_532).abs() < 1e-6, "{hi}");
    let [lo, hi] = wilson_ci95(5, 10);
    assert!((lo - 0.236_593).abs() < 1e-6 && (hi - 0.763_407).abs() < 1e-6);
    let s = Spread::of(&[4.0, 1.0, 3.0, 2.0, 5.0]).expect("values");
    assert_eq!((s.mean, s.min, s.p50, s.max), (3.0, 1.0, 3.0, 5.0));
    assert!((s.sd - 2.5f64.sqrt()).abs() < 1e-15);
    assert!((s.p5 - 1.2).abs() < 1e-12 && (s.p95 - 4.8).abs() < 1e-12);
    assert_eq!(Spread::of(&[]), None);
}

#[test]
fn the_table_is_typed_and_its_csv_keeps_every_bit() {
    let all = people(WIDE, 4);
    let metrics: Vec<_> = all
        .iter()
        .map(|p| {
            let (s, params) = p.spec.resolve().expect("valid");
            run_scenario(&s, params, |_, _| {}).expect("runs")
        })
        .collect();
    let t = table(&all, &metrics);
    let names: Vec<&str> = t.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        &names[..3],
        [
            "person",
            "person_stiffness_n_per_m",
            "person_damping_ns_per_m"
        ]
    );
    // Every key of the metrics' JSON (nested ones dotted) is a column.
    let json = serde_json::to_value(metrics[0]).expect("json");
    let mut keys = Vec::new();
    for (k, v) in json.as_object().expect("object") {
        match v {
            serde_json::Value::Object(inner) => {
                keys.extend(inner.keys().map(|i| format!("{k}.{i}")));
            }
            serde_json::Value::Array(items) => {
                keys.extend((0..items.len()).map(|i| format!("{k}.{i}")));
            }
            _ => keys.push(k.clone()),
        }
    }
    for k in &keys {
        assert!(
            names.contains(&k.as_str()),
            "metric {k} missing from the table"
        );
    }
    assert_eq!(
        names.len(),
        9 + keys.len(),
        "the person, 8 draws, the metrics"
    );
    assert!(names.contains(&"effort.peak_force_n") && names.contains(&"final_pose.2"));
    let col = |name: &str| &t.iter().find(|(n, _)| n == name).expect(name).1;
    assert_eq!(col("person"), &Column::Int(vec![0, 1, 2, 3]));
    assert!(matches!(col("detached"), Column::Bool(_)));
    assert!(
        matches!(col("sensor_hz"), Column::Float(_)),
        "whole floats stay floats"
    );
    assert!(matches!(col("effort.power_sign_changes"), Column::Int(_)));
    let mut csv = Vec::new();
    write_table_csv(&t, &mut csv).expect("write");
    let csv = String::from_utf8(csv).expect("utf8");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 5);
    let row1: Vec<&str> = lines[2].split(',').collect();
    let lever = names.iter().position(|n| *n == "lever_m").expect("lever");
    assert_eq!(
        row1[lever].parse::<f64>().expect("float"),
        all[1].draws.lever_m
    );
    let hz = names.iter().position(|n| *n == "sensor_hz").expect("hz");
    assert!(row1[hz].ends_with(".0"), "{}", row1[hz]);
    let summary = summarize(&metrics).expect("people");
    assert_eq!(summary.n, 4);
    assert_eq!(
        summary.energy_j.mean,
        metrics.iter().map(|m| m.energy_j).sum::<f64>() / 4.0
    );
    let empty = MetricsAccumulator::new(&Scenario::default(), &crate::params::Params::default());
    assert_eq!(
        summarize(&[empty.finish()]).map(|s| s.energy_j.sd),
        Some(0.0)
    );
}
