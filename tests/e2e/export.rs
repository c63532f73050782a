//! The authors' columns of a recorded trial: `tandem export
//! --trial DIR/NAME --columns authors|all` and `GET
//! /api/recordings/NAME.csv?columns=authors` give exactly the 18 columns of
//! DESIGN §6 (the authors' MATLAB script names 18 variables and fails on
//! more), each cell's text as the recorder wrote it; `all` the file as is.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::support::http::request;
use crate::support::served::{Served, TOKEN};
use crate::support::{Scratch, run, tandem};

/// An authorised GET: (status, body text).
fn get_text(served: &Served, path: &str) -> (u16, String) {
    let r = request(&served.addr, "GET", path, Some(TOKEN), None, &[]);
    (r.status, r.text())
}

const AUTHORS: &str = "time(sec),v_x(m/s),v_y(m/s),omega_z(rad/s),f_x(N),f_y(N),tau_z(Nm),p_x(m),p_y(m),theta_z(rad),Power(Watt),d_factor,f_1(N),f_2(N),f_3(N),f_4(N),f_m(N),-f_v";

/// Records one live sim trial (a scripted move for ~0.6 s) into `dir` and
/// returns its name once its files are finished (the MCAP has its summary).
fn record_a_trial(served: &Served, dir: &Path) -> String {
    served.start_scenario(r#"{"scenario": "translate", "start_delay_s": 0.0, "move_time_s": 1.0}"#);
    std::thread::sleep(Duration::from_millis(600));
    let (s, b) = served.api_blocking("POST", "/api/control/stop", Some("{}"));
    assert_eq!(s, 200, "{b}");
    let start = Instant::now();
    loop {
        let (_, list) = served.api_blocking("GET", "/api/recordings", None);
        let finished = list["recordings"]
            .as_array()
            .cloned()
            .unwrap_or_default()
            .iter()
            .filter_map(|r| r["name"].as_str().map(str::to_owned))
            .find(|name| {
                std::fs::read(dir.join(format!("{name}.mcap")))
                    .is_ok_and(|b| mcap::Summary::read(&b).ok().flatten().is_some())
            });
        if let Some(name) = finished {
            return name;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no finished trial: {list}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The first 18 cells of each line of `text`, as written.
fn first_18(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').take(18).map(str::to_owned).collect())
        .collect()
}

fn cells(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect()
}

#[test]
fn a_live_trial_exports_the_authors_18_columns_cell_for_cell() {
    let scratch = Scratch::new("export-authors");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let name = record_a_trial(&served, &dir);
    let original = std::fs::read_to_string(dir.join(format!("{name}.csv"))).expect("csv");
    let want = first_18(&original);
    assert!(
        want.len() > 50,
        "a trial of some length: {} lines",
        want.len()
    );
    assert!(
        original.lines().next().expect("header").split(',').count() > 18,
        "the trial carries more than the authors' columns"
    );

    // The CLI, into a file.
    let out = scratch.path("authors.csv");
    let trial = dir.join(&name);
    let o = run(tandem()
        .args(["export", "--columns", "authors", "--trial"])
        .arg(&trial)
        .arg("--output")
        .arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let exported = std::fs::read_to_string(&out).expect("export");
    assert_eq!(exported.lines().next(), Some(AUTHORS));
    let got = cells(&exported);
    assert!(
        got.iter().all(|r| r.len() == 18),
        "18 columns on every line"
    );
    assert_eq!(got, want, "cell for cell the original's first 18");

    // The CLI to stdout gives the same bytes.
    let o = run(tandem()
        .args(["export", "--columns", "authors", "--trial"])
        .arg(&trial));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8(o.stdout).expect("utf8"), exported);

    // `all` is the file as it is.
    let all = scratch.path("all.csv");
    let o = run(tandem()
        .args(["export", "--columns", "all", "--trial"])
        .arg(&trial)
        .arg("--output")
        .arg(&all));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&all).expect("all"), original);

    // The API, both ways.
    let r = get_text(
        &served,
        &format!("/api/recordings/{name}.csv?columns=authors"),
    );
    assert_eq!(r.0, 200);
    assert_eq!(r.1, exported, "the API's projection is the CLI's");
    let r = get_text(&served, &format!("/api/recordings/{name}.csv?columns=all"));
    assert_eq!((r.0, r.1.as_str()), (200, original.as_str()));
    let r = get_text(&served, &format!("/api/recordings/{name}.csv"));
    assert_eq!((r.0, r.1.as_str()), (200, original.as_str()));

    // Refusals name the field and the rule.
    for query in ["columns=matlab", "columns=authors&columns=all"] {
        let (s, b) =
            served.api_blocking("GET", &format!("/api/recordings/{name}.csv?{query}"), None);
        assert_eq!(s, 422, "{query}: {b}");
        assert_eq!(b["field"], "columns", "{b}");
        assert!(
            b["rule"].as_str().is_some_and(|r| r.contains("`authors`")),
            "{b}"
        );
    }
    let (s, b) = served.api_blocking(
        "GET",
        &format!("/api/recordings/{name}.mcap?columns=authors"),
        None,
    );
    assert_eq!(
        (s, &b["field"]),
        (422, &serde_json::json!("columns")),
        "{b}"
    );
}

#[test]
fn export_refuses_a_missing_trial_and_its_own_input_as_output() {
    let scratch = Scratch::new("export-refusals");
    let o = run(tandem()
        .args(["export", "--columns", "authors", "--trial"])
        .arg(scratch.path("nope")));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nope.csv"), "{err}");

    let csv = scratch.path("t.csv");
    std::fs::write(&csv, format!("{AUTHORS}\n{}\n", ["1"; 18].join(","))).expect("write");
    let o = run(tandem()
        .args(["export", "--columns", "all", "--trial"])
        .arg(scratch.path("t"))
        .arg("--output")
        .arg(&csv));
    assert!(!o.status.success(), "it would truncate its input");
    assert!(
        std::fs::read_to_string(&csv)
            .expect("kept")
            .ends_with("1\n")
    );

    // A CSV without the authors' columns: the missing one is named.
    std::fs::write(&csv, "time(sec),v_x(m/s)\n0,1\n").expect("write");
    let o = run(tandem().args(["export", "--trial"]).arg(&csv));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("missing column `v_y(m/s)`"), "{err}");
    let o = run(tandem()
        .args(["export", "--columns", "matlab", "--trial"])
        .arg(&csv));
    assert!(!o.status.success(), "an unknown --columns is refused");
}
