//! `POST /api/experiments {"population": …, "n": …}`: the batch
//! is the people `tandem population` draws, its metrics and summary equal
//! the CLI's bit for bit, and a bad population is refused naming the field.

use serde_json::{Value, json};

use super::Served;
use super::experiments::wait_done;
use crate::support::{Scratch, run, tandem};

fn spec() -> Value {
    json!({"scenario": "arc", "seed": 3,
        "scenario_overrides": {"duration_s": 5.0},
        "draws": {
            "person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 60}},
            "lever_m": {"uniform": {"lo": 0.45, "hi": 0.8}},
            "move_time_s": {"normal": {"mean": 3, "sd": 0.5, "lo": 2}},
            "robot_lag_s": {"choice": [0.05, 0.1, 0.2]},
            "sensor_hz": {"choice": [10, 500]}}})
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_population_batch_equals_tandem_population_bit_for_bit() {
    let served = Served::start();
    let body = json!({"population": spec(), "n": 10, "params": {"f0": 30}, "bap": true});
    let (s, b) = served.api("POST", "/api/experiments", Some(body)).await;
    assert_eq!(s, 202, "{b}");
    let report = wait_done(&served, b["id"].as_str().expect("id")).await;
    assert_eq!(report["status"], "done", "{report}");
    let people = report["population"]["people"].as_array().expect("people");
    assert_eq!(people.len(), 10);

    let scratch = Scratch::new("population-rest");
    let spec_path = scratch.path("pop.json");
    let params_path = scratch.path("p.json");
    std::fs::write(&spec_path, spec().to_string()).expect("write");
    std::fs::write(&params_path, r#"{"f0": 30}"#).expect("write");
    let table = scratch.path("table.csv");
    let out = run(tandem()
        .arg("population")
        .arg("--spec")
        .arg(&spec_path)
        .args(["--n", "10", "--bap", "on", "--json", "--params"])
        .arg(&params_path)
        .arg("--output")
        .arg(&table));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli_summary: Value = serde_json::from_slice(&out.stdout).expect("summary");
    assert_eq!(report["population"]["summary"], cli_summary);

    let csv = std::fs::read_to_string(&table).expect("table");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    for (k, line) in lines.enumerate() {
        let row: Vec<&str> = line.split(',').collect();
        let number = |cell: &str| cell.parse::<f64>().expect("number").to_bits();
        let person = &people[k];
        for key in [
            "lever_m",
            "person_stiffness_n_per_m",
            "move_time_s",
            "sensor_hz",
        ] {
            assert_eq!(
                Some(number(row[col(key)])),
                person[key].as_f64().map(f64::to_bits),
                "person {k} {key}"
            );
        }
        let metrics = &report["results"][k]["metrics"];
        assert_eq!(report["results"][k]["run"], k);
        assert_eq!(
            Some(number(row[col("energy_j")])),
            metrics["energy_j"].as_f64().map(f64::to_bits)
        );
        assert_eq!(
            Some(number(row[col("effort.peak_force_n")])),
            metrics["effort"]["peak_force_n"].as_f64().map(f64::to_bits)
        );
        assert_eq!(row[col("detached")], metrics["detached"].to_string());
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_bad_population_names_the_field() {
    let served = Served::start();
    let mut bad = spec();
    bad["draws"]["lever_m"]["uniform"]["lo"] = json!(-1);
    let cases = [
        (
            json!({"population": bad, "n": 5}),
            "population.draws.lever_m.uniform.lo",
            "> 0",
        ),
        (json!({"population": spec()}), "n", "required"),
        (json!({"population": spec(), "n": 0}), "n", "at least 1"),
        (
            json!({"population": spec(), "n": 20000}),
            "n",
            "at most 10000",
        ),
        (
            json!({"population": spec(), "n": 2, "params": {"k1": -1}}),
            "params.k1",
            "> 0",
        ),
        (
            json!({"population": spec(), "n": 2, "runs": [{"scenario": "arc"}]}),
            "runs",
            "absent",
        ),
        (
            json!({"runs": [{"scenario": "arc"}], "n": 2}),
            "n",
            "only allowed",
        ),
    ];
    for (body, field, rule) in cases {
        let (s, b) = served
            .api("POST", "/api/experiments", Some(body.clone()))
            .await;
        assert_eq!((s, b["field"].as_str()), (422, Some(field)), "{body}: {b}");
        assert!(b["rule"].as_str().is_some_and(|r| r.contains(rule)), "{b}");
        assert_eq!(b["run"], Value::Null);
    }
    let mut unknown = spec();
    unknown["draws"]["wobble"] = json!({"fixed": 1});
    let (s, b) = served
        .api(
            "POST",
            "/api/experiments",
            Some(json!({"population": unknown, "n": 2})),
        )
        .await;
    assert_eq!(s, 422, "{b}");
    assert!(
        b["field"].as_str().is_some_and(|f| f.contains("wobble")),
        "{b}"
    );
    let (s, _) = served.api("GET", "/api/experiments/e1", None).await;
    assert_eq!(s, 404, "nothing was queued");
}
