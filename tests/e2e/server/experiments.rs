//! `POST /api/experiments` end to end: a batch of 200 runs equals `tandem
//! sim` for the same inputs bit for bit; invalid batches are refused with
//! the run index and the field; DELETE cancels.

use std::time::{Duration, Instant};

use serde_json::{Value, json};

use super::Served;
use crate::support::{Scratch, run, tandem};

/// Run k of the study: every switch and override varied.
fn spec(k: usize) -> Value {
    let scenario = if k.is_multiple_of(2) {
        "translate"
    } else {
        "arc"
    };
    let damping = ["variable", "low", "high"][k % 3];
    let hz = [10.0, 50.0, 500.0][(k / 3) % 3];
    let lever = 0.5 + 0.01 * (k % 20) as f64;
    json!({
        "scenario": scenario,
        "scenario_overrides": {"lever_m": lever, "start_delay_s": 0.2},
        "params": {"k2": 1.0 + (k % 4) as f64, "zeta_high": 1.5},
        "bap": !k.is_multiple_of(5),
        "damping_mode": damping,
        "sensor_hz": hz,
        "duration_s": 1.5,
    })
}

pub(super) async fn wait_done(served: &Served, id: &str) -> Value {
    let start = Instant::now();
    loop {
        let (s, report) = served
            .api("GET", &format!("/api/experiments/{id}"), None)
            .await;
        assert_eq!(s, 200, "{report}");
        if report["status"] != "running" {
            return report;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "batch still running"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_batch_of_200_runs_equals_tandem_sim_bit_for_bit() {
    let served = Served::start();
    let runs: Vec<Value> = (0..200).map(spec).collect();
    let (s, body) = served
        .api("POST", "/api/experiments", Some(json!({"runs": runs})))
        .await;
    assert_eq!(s, 202, "{body}");
    let id = body["id"].as_str().expect("id").to_owned();
    let report = wait_done(&served, &id).await;
    assert_eq!(report["status"], "done", "{report}");
    assert_eq!(
        (report["done"].as_u64(), report["total"].as_u64()),
        (Some(200), Some(200))
    );
    let results = report["results"].as_array().expect("results");
    assert_eq!(results.len(), 200);

    let scratch = Scratch::new("batch-vs-cli");
    for (k, result) in results.iter().enumerate() {
        assert_eq!(
            result["run"].as_u64(),
            Some(k as u64),
            "results in run order"
        );
        let r = &runs[k];
        let scenario_file = scratch.path("scenario.json");
        let params_file = scratch.path("params.json");
        std::fs::write(&scenario_file, r["scenario_overrides"].to_string()).expect("write");
        std::fs::write(&params_file, r["params"].to_string()).expect("write");
        let out_csv = scratch.path("cli.csv");
        let out = run(tandem()
            .args(["sim", "--scenario", r["scenario"].as_str().expect("kind")])
            .arg("--scenario-file")
            .arg(&scenario_file)
            .arg("--params")
            .arg(&params_file)
            .args(["--bap", if r["bap"] == true { "on" } else { "off" }])
            .args(["--damping", r["damping_mode"].as_str().expect("mode")])
            .args(["--sensor-hz", &r["sensor_hz"].to_string()])
            .args(["--duration", &r["duration_s"].to_string()])
            .arg("--output")
            .arg(&out_csv));
        assert!(
            out.status.success(),
            "run {k}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let cli: Value = serde_json::from_slice(&out.stdout).expect("metrics JSON");
        assert_eq!(result["metrics"], cli, "run {k}: batch vs tandem sim");
        if k % 50 == 7 {
            let (s, csv) = served
                .get_bytes(&format!("/api/experiments/{id}/runs/{k}.csv"))
                .await;
            assert_eq!(s, 200);
            assert_eq!(
                csv,
                std::fs::read(&out_csv).expect("cli csv"),
                "run {k}: log CSV"
            );
        }
    }
    let (s, _) = served
        .get_bytes(&format!("/api/experiments/{id}/runs/200.csv"))
        .await;
    assert_eq!(s, 404, "no run 200");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_invalid_batch_names_the_run_and_the_field_and_cancel_stops_it() {
    let served = Served::start();
    let mut bad = spec(0);
    bad["params"]["mass_xy"] = json!(-1.0);
    let (s, b) = served
        .api(
            "POST",
            "/api/experiments",
            Some(json!({"runs": [spec(1), bad]})),
        )
        .await;
    assert_eq!(
        (s, b["run"].clone(), b["field"].clone()),
        (422, json!(1), json!("params.mass_xy")),
        "{b}"
    );
    assert!(b["rule"].as_str().is_some_and(|r| r.contains("> 0")), "{b}");

    let mut unknown = spec(2);
    unknown["scenario_overrides"]["wobble"] = json!(1);
    let (s, b) = served
        .api(
            "POST",
            "/api/experiments",
            Some(json!({"runs": [spec(1), spec(3), unknown]})),
        )
        .await;
    assert_eq!((s, b["run"].clone()), (422, json!(2)), "{b}");
    assert!(
        b["field"].as_str().is_some_and(|f| f.contains("wobble")),
        "{b}"
    );

    let (s, b) = served
        .api(
            "POST",
            "/api/experiments",
            Some(json!({"runs": [{"scenario": "walk"}]})),
        )
        .await;
    assert_eq!((s, b["run"].clone()), (422, json!(0)), "{b}");
    let (s, b) = served
        .api("POST", "/api/experiments", Some(json!({"runs": []})))
        .await;
    assert_eq!((s, b["field"].clone()), (422, json!("runs")), "{b}");
    let (s, _) = served.api("GET", "/api/experiments/e1", None).await;
    assert_eq!(s, 404, "nothing was queued");

    let long: Vec<Value> = (0..100)
        .map(|_| json!({"scenario": "translate", "duration_s": 300.0}))
        .collect();
    let (s, b) = served
        .api("POST", "/api/experiments", Some(json!({"runs": long})))
        .await;
    assert_eq!(s, 202, "{b}");
    let id = b["id"].as_str().expect("id").to_owned();
    let (s, b) = served
        .api("DELETE", &format!("/api/experiments/{id}"), None)
        .await;
    assert_eq!((s, b["status"].clone()), (200, json!("cancelled")), "{b}");
    assert!(b["done"].as_u64().expect("done") < 100);
}
