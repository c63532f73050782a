//! `examples/trial_to_pandas.py`: a synthetic trial (a log CSV
//! with a live trial's extra text columns, and its `NAME.trial.json`) loads
//! into a DataFrame with its labels and events, and the command prints its
//! summary. It runs with the project's Python, `target/pyenv` (made by
//! `scripts/prerequisites.sh`); without it the test fails under `CI=true`
//! and says SKIPPED loudly elsewhere.

use crate::support::{Scratch, python, repo, run};

const HEADER: &str = "time(sec),v_x(m/s),v_y(m/s),omega_z(rad/s),f_x(N),f_y(N),tau_z(Nm),p_x(m),p_y(m),theta_z(rad),Power(Watt),d_factor,f_1(N),f_2(N),f_3(N),f_4(N),f_m(N),-f_v,W(J),dW_dfm,E(J),detached,dt(sec),barrier_violated,seq,mode,fault";

fn write_trial(scratch: &Scratch, name: &str) {
    let mut csv = format!("{HEADER}\n");
    for k in 0..7u32 {
        let t = f64::from(k) * 0.002;
        let mode = if k < 5 { "running" } else { "stopping" };
        let fault = if k == 6 {
            "\"sensor stale, 120 ms\""
        } else {
            ""
        };
        let cells: Vec<String> = (0..24)
            .map(|i| match i {
                0 => t.to_string(),
                21 | 23 => "0".to_owned(),
                22 => "0.002".to_owned(),
                _ => format!("{}.5", i + k),
            })
            .collect();
        csv.push_str(&format!(
            "{},{},{mode},{fault}\n",
            cells.join(","),
            1000 + k
        ));
    }
    std::fs::write(scratch.path(&format!("{name}.csv")), csv).expect("csv");
    let trial = serde_json::json!({
        "format": "tandem-trial",
        "version": 1,
        "name": name,
        "labels": {"subject": "S07", "condition": "bap-off", "notes": "second try, after a break"},
        "backend": "sim",
        "software": {"version": "0.1.0", "commit": null},
        "started_utc": "2026-12-16T23:10:27Z",
        "period_s": 0.002,
        "first_seq": 1000,
        "params": {"k1": 1.0, "k2": 2.0, "bap": true, "damping_mode": "variable"},
        "events": [
            {"seq": 1000, "t": 0.0, "kind": "start", "field": null, "from": null, "to": null},
            {"seq": 1002, "t": 0.004, "kind": "param", "field": "bap", "from": "true", "to": "false"},
            {"seq": 1005, "t": 0.01, "kind": "stop"}
        ],
        "scenario": null,
        "calibration": null,
        "loop": {"ticks": 7},
        "metrics": {"energy_j": 1.5, "detached": false, "detached_at_s": null},
        "complete": true
    });
    std::fs::write(
        scratch.path(&format!("{name}.trial.json")),
        serde_json::to_string_pretty(&trial).expect("json"),
    )
    .expect("trial.json");
}

#[test]
fn a_trial_loads_into_pandas_with_its_labels_and_events() {
    let Some(python) = python() else { return };
    let scratch = Scratch::new("pandas-example");
    write_trial(&scratch, "trial-20261216-231027-000");
    let script = repo("examples/trial_to_pandas.py");
    let out = run(std::process::Command::new(&python)
        .arg(&script)
        .arg(scratch.path("trial-20261216-231027-000")));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    for want in [
        "name: trial-20261216-231027-000",
        "rows: 7",
        "columns: 27",
        "subject: S07",
        "condition: bap-off",
        "notes: second try, after a break",
        "backend: sim",
        "started_utc: 2026-12-16T23:10:27Z",
        "time_s: 0.0 .. 0.012",
        "params: 4",
        "events: 3",
        "events.param: 1",
        "events.start: 1",
        "events.stop: 1",
        "metrics.energy_j: 1.5",
        "complete: True",
    ] {
        assert!(lines.contains(&want), "no `{want}` in:\n{stdout}");
    }

    // As a library: the attrs, the events as a DataFrame, text columns kept.
    let code = r#"
import sys
sys.path.insert(0, sys.argv[1])
from trial_to_pandas import load_trial
df = load_trial(sys.argv[2] + ".csv")
ev = df.attrs["events"]
assert list(ev.columns[:6]) == ["seq", "t", "kind", "field", "from", "to"], ev.columns
assert ev["kind"].tolist() == ["start", "param", "stop"]
assert ev.loc[1, "to"] == "false" and int(ev.loc[1, "seq"]) == 1002
assert df.attrs["params"]["k2"] == 2.0
assert df["fault"].iloc[6] == "sensor stale, 120 ms", df["fault"].tolist()
assert df["mode"].tolist()[-1] == "stopping"
assert df["seq"].iloc[0] == 1000
print("library ok", len(df))
"#;
    let out = run(std::process::Command::new(&python)
        .args(["-c", code])
        .arg(repo("examples"))
        .arg(scratch.path("trial-20261216-231027-000")));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "library ok 7");

    // Without its trial.json the CSV still loads, with empty labels.
    std::fs::remove_file(scratch.path("trial-20261216-231027-000.trial.json")).expect("rm");
    let out = run(std::process::Command::new(&python)
        .arg(&script)
        .arg(scratch.path("trial-20261216-231027-000")));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("rows: 7") && stdout.contains("events: 0"),
        "{stdout}"
    );
}
