//! Trials a lab can trust: a labelled live sim trial with a
//! mid-trial PATCH, a BAP toggle, skipped periods (the server stopped
//! 100 ms with SIGSTOP) and an e-stop is described by its NAME.trial.json
//! and `tandem replay --trial` reproduces every cell of its CSV; with
//! `--bap off` the replay is a what-if that prints its comparison.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use super::{Served, records_until};
use crate::support::{Scratch, run, tandem};

fn signal(served: &Served, sig: &str) {
    let status = Command::new("kill")
        .args([sig, &served.child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success(), "kill {sig}");
}

/// The finished trial in `dir`: its name and `NAME.trial.json`, once that
/// file says `complete`.
pub async fn finished_trial(dir: &Path) -> (String, Value) {
    let start = Instant::now();
    loop {
        let found = std::fs::read_dir(dir).ok().and_then(|entries| {
            entries.filter_map(Result::ok).find_map(|e| {
                let file = e.file_name().to_string_lossy().into_owned();
                let name = file.strip_suffix(".trial.json")?.to_owned();
                let text = std::fs::read_to_string(e.path()).ok()?;
                let v: Value = serde_json::from_str(&text).ok()?;
                (v["complete"] == true).then_some((name, v))
            })
        });
        if let Some(found) = found {
            return found;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no complete trial file in {}",
            dir.display()
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// `tandem replay --trial` into `out`; the CSVs must be equal byte for
/// byte. Returns the replay's report line.
pub fn assert_replays_exactly(dir: &Path, name: &str, out: &Path) -> String {
    let output = run(tandem()
        .arg("replay")
        .arg("--trial")
        .arg(dir.join(name))
        .arg("--output")
        .arg(out));
    let report = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "{report}");
    let recorded = std::fs::read_to_string(dir.join(format!("{name}.csv"))).expect("csv");
    let replayed = std::fs::read_to_string(out).expect("replayed");
    assert_eq!(recorded.lines().count(), replayed.lines().count());
    for (k, (a, b)) in recorded.lines().zip(replayed.lines()).enumerate() {
        assert_eq!(a, b, "line {k} of {name}.csv");
    }
    assert!(report.contains("every cell equals"), "{report}");
    report
}

/// The scripted person walks an arc from now, and the controller follows.
async fn start_arc(served: &Served) {
    let (s, b) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "arc", "start_delay_s": 0.0})),
        )
        .await;
    assert_eq!(s, 200, "{b}");
    let (s, b) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(s, 200, "{b}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_labelled_live_trial_replays_cell_for_cell() {
    let scratch = Scratch::new("trial-replay");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let labels = json!({"subject": "S07", "condition": "bap-toggle", "notes": "replay test"});
    let (s, b) = served.api("PUT", "/api/trial", Some(labels.clone())).await;
    assert_eq!(s, 200, "{b}");
    let (mut ws, _) = served.telemetry("").await;
    start_arc(&served).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    let (s, b) = served
        .api("PATCH", "/api/params", Some(json!({"k1": 12.5})))
        .await;
    assert_eq!(s, 200, "{b}");
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (s, b) = served
        .api("PATCH", "/api/params", Some(json!({"bap": false})))
        .await;
    assert_eq!(s, 200, "{b}");
    tokio::time::sleep(Duration::from_millis(200)).await;
    signal(&served, "-STOP");
    std::thread::sleep(Duration::from_millis(100));
    signal(&served, "-CONT");
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (s, b) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!(s, 200, "{b}");
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "estopped"
    })
    .await;

    let (name, trial) = finished_trial(&dir).await;
    assert_eq!(trial["labels"], labels);
    assert_eq!(trial["backend"], "sim");
    assert_eq!(trial["format"], "tandem-trial");
    assert!(
        trial["software"]["version"].is_string(),
        "{}",
        trial["software"]
    );
    // Built from this checkout (server/build.rs): the commit it was built at.
    if crate::support::repo(".git").exists() {
        let commit = trial["software"]["commit"].as_str().unwrap_or_default();
        assert!(
            commit.len() == 40 && commit.bytes().all(|b| b.is_ascii_hexdigit()),
            "{}",
            trial["software"]
        );
    }
    assert!(trial["scenario"].is_object(), "{}", trial["scenario"]);
    assert!(
        trial["loop"]["skipped_periods"].as_u64().expect("skipped") >= 10,
        "the 100 ms stop skipped periods: {}",
        trial["loop"]
    );
    assert_eq!(trial["loop"]["records_lost"], 0);
    let kinds: Vec<&str> = trial["events"]
        .as_array()
        .expect("events")
        .iter()
        .filter_map(|e| e["kind"].as_str())
        .collect();
    for kind in ["start", "param", "estop", "mode", "fault"] {
        assert!(kinds.contains(&kind), "{kind} in {kinds:?}");
    }
    let params: Vec<&str> = trial["events"]
        .as_array()
        .expect("events")
        .iter()
        .filter(|e| e["kind"] == "param")
        .filter_map(|e| e["field"].as_str())
        .collect();
    assert_eq!(params, ["k1", "bap"]);
    assert!(
        trial["metrics"]["energy_j"].is_number(),
        "{}",
        trial["metrics"]
    );

    let report = assert_replays_exactly(&dir, &name, &scratch.path("replayed.csv"));
    eprintln!("{report}");

    // GET /api/recordings/NAME is the trial file.
    let (s, body) = served
        .api("GET", &format!("/api/recordings/{name}"), None)
        .await;
    assert_eq!(s, 200, "{body}");
    assert_eq!(body["name"], name.as_str());
    assert_eq!(body["labels"], labels);

    // A what-if: the same inputs with the barrier off all along.
    let output = run(tandem()
        .arg("replay")
        .arg("--trial")
        .arg(dir.join(&name))
        .args(["--bap", "off"]));
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let what_if: Value = serde_json::from_slice(&output.stdout).expect("one JSON object");
    // A sim trial: the world is stepped under the replayed commands, and
    // unchanged it reproduces the recording (the world's start is in the
    // trial file; the script alone drove it, SIGSTOP and all).
    assert_eq!(what_if["closed_loop"], true, "{what_if}");
    assert_eq!(
        what_if["closed_loop_reproduces_recording"], true,
        "{what_if}"
    );
    for side in ["recorded", "replayed"] {
        for key in ["energy_j", "detached", "min_f_m_n", "max_dv_xy"] {
            assert!(!what_if[side][key].is_null(), "{side}.{key}: {what_if}");
        }
    }
    assert!(
        what_if["max_omega_difference"].as_f64().expect("number") > 0.0,
        "without the barrier torque the turn differs: {what_if}"
    );
}

/// The what-if: a held arc trial (the barrier on, the object
/// stays on the cup) replayed with `--bap off` detaches, closed loop
/// against the scripted person; `--bap on` changes nothing.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_held_arc_trial_detaches_in_its_bap_off_what_if() {
    let scratch = Scratch::new("trial-what-if");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let (mut ws, _) = served.telemetry("").await;
    start_arc(&served).await;
    tokio::time::sleep(Duration::from_secs(4)).await;
    let (s, b) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(s, 200, "{b}");
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "idle" && r["v"][0] == 0.0 && r["v"][2] == 0.0
    })
    .await;
    let (name, trial) = finished_trial(&dir).await;
    assert_eq!(
        trial["metrics"]["detached"], false,
        "held: {}",
        trial["metrics"]
    );
    assert!(trial["sim_start"].is_object(), "the world's start is kept");
    let what_if = |bap: &str| -> Value {
        let output = run(tandem()
            .arg("replay")
            .arg("--trial")
            .arg(dir.join(&name))
            .args(["--bap", bap]));
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        serde_json::from_slice(&output.stdout).expect("one JSON object")
    };
    let off = what_if("off");
    assert_eq!(off["closed_loop"], true, "{off}");
    assert_eq!(off["closed_loop_reproduces_recording"], true, "{off}");
    assert_eq!(off["recorded"]["detached"], false, "{off}");
    assert_eq!(off["replayed"]["detached"], true, "{off}");
    assert!(off["replayed"]["detached_at_s"].is_number(), "{off}");
    let on = what_if("on");
    assert_eq!(on["replayed"], on["recorded"], "{on}");
    assert_eq!(on["max_omega_difference"], 0.0, "{on}");
}
