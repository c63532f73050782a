//! A PATCH that changes nothing is not recorded: a script re-sending its
//! parameter set at 419 PATCH/s grew `trial.json` to 15.9 MB in 60 s, one
//! applied "params" command per PATCH. Now only a change is applied and
//! recorded, and the file lists at most `[recordings] max_trial_commands`
//! commands however many real changes a script makes (the rest counted,
//! the trial then refused for exact replay).

use serde_json::{Value, json};

use crate::server::trial_replay::finished_trial;
use crate::support::served::{Served, serve_command};
use crate::support::{Scratch, run, tandem};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_patch_that_changes_nothing_is_not_applied_or_recorded() {
    let scratch = Scratch::new("trial-file-patches");
    let dir = scratch.path("recordings");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf-8")]);
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200, "{body}");
    let same = json!({"zeta_low": 0.1});
    for _ in 0..200 {
        let (status, body) = served.api("PATCH", "/api/params", Some(same.clone())).await;
        assert_eq!((status, &body["zeta_low"]), (200, &json!(0.1)), "{body}");
    }
    // One real change among them is applied and recorded.
    let (status, body) = served
        .api("PATCH", "/api/params", Some(json!({"zeta_low": 0.2})))
        .await;
    assert_eq!((status, &body["zeta_low"]), (200, &json!(0.2)), "{body}");
    let (status, body) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{body}");

    let (_, trial) = finished_trial(&dir).await;
    let kinds: Vec<&Value> = trial["commands"]
        .as_array()
        .expect("commands")
        .iter()
        .map(|c| &c["kind"])
        .collect();
    let params = kinds.iter().filter(|k| **k == "params").count();
    assert_eq!(params, 1, "only the change is recorded: {kinds:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn real_changes_past_the_bound_are_counted_not_listed() {
    let scratch = Scratch::new("trial-file-bound");
    let dir = scratch.path("recordings");
    let config = scratch.path("tandem.toml");
    std::fs::write(&config, "[recordings]\nmax_trial_commands = 16\n").expect("config");
    let served = Served::spawn(
        serve_command("127.0.0.1:0")
            .arg("--config")
            .arg(&config)
            .arg("--recordings")
            .arg(&dir),
    );
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200, "{body}");
    // Forty real changes, as a tuning script makes them.
    for k in 0..40 {
        let zeta = if k % 2 == 0 { 0.2 } else { 0.1 };
        let (status, body) = served
            .api("PATCH", "/api/params", Some(json!({"zeta_low": zeta})))
            .await;
        assert_eq!(status, 200, "{body}");
    }
    let (status, body) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{body}");
    let (name, trial) = finished_trial(&dir).await;
    let listed = trial["commands"].as_array().expect("commands").len();
    assert_eq!(listed, 16, "the file lists its bound");
    let dropped = trial["loop"]["commands_dropped"].as_u64().expect("counted");
    // 40 changes and the start and stop requests, less those listed.
    assert!(dropped >= 40 + 1 - 16, "dropped {dropped}");
    // The events files hold every change, written once each.
    let events = std::fs::read_to_string(dir.join(format!("{name}.events.jsonl"))).expect("events");
    let changes = events.lines().filter(|l| l.contains("zeta_low")).count();
    assert_eq!(changes, 40, "every change in the events file");
    // Not exactly replayable, and told so.
    let out = run(tandem()
        .args(["replay", "--trial"])
        .arg(dir.join(&name))
        .arg("--output")
        .arg(scratch.path("replayed.csv")));
    assert!(
        !out.status.success(),
        "replay of a trial with commands past the bound"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("commands_dropped"), "{err}");
}
