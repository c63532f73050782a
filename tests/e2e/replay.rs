//! `tandem replay` against an independent implementation of DESIGN §3
//! (tests/reference/replay_reference.py, standard-library Python written from
//! the design text), column by column to 1e-9, and its input errors.

use crate::support::{Csv, Scratch, repo, run, tandem};

fn compare(ours: &Csv, reference: &Csv) -> usize {
    assert_eq!(ours.rows.len(), reference.rows.len(), "tick count");
    let mut checked = 0;
    for name in &reference.header {
        let (a, b) = (ours.column(name), reference.column(name));
        for (k, (x, y)) in a.iter().zip(&b).enumerate() {
            let tol = 1e-9 * (1.0 + x.abs().max(y.abs()));
            assert!(
                (x - y).abs() <= tol,
                "column {name}, tick {k}: tandem {x} vs reference {y}"
            );
        }
        checked += 1;
    }
    checked
}

fn replay_both(scratch: &Scratch, extra: &[&str]) -> (Csv, Csv) {
    let input = repo("tests/fixtures/force_profile.csv");
    let ours = scratch.path("ours.csv");
    let out = run(tandem()
        .args(["replay", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(&ours)
        .args(extra));
    assert!(
        out.status.success(),
        "tandem replay: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let reference = scratch.path("reference.csv");
    let out = run(std::process::Command::new("python3")
        .arg(repo("tests/reference/replay_reference.py"))
        .arg(&input)
        .arg(&reference)
        .args(extra.iter().filter(|a| **a != "--params")));
    assert!(
        out.status.success(),
        "reference: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    (Csv::read(&ours), Csv::read(&reference))
}

#[test]
fn replay_matches_the_independent_reference_in_every_column() {
    let scratch = Scratch::new("replay-default");
    let (ours, reference) = replay_both(&scratch, &[]);
    assert_eq!(compare(&ours, &reference), 22);
    // The fixture does reach the barrier and the variable damping moves.
    assert!(
        ours.column("-f_v").iter().any(|x| x.abs() > 0.1),
        "BAP acted"
    );
    let zeta = ours.column("d_factor");
    assert!(zeta.iter().any(|z| *z < 0.5) && zeta.iter().any(|z| *z > 0.99));
    // 12 s of 10 Hz samples on the 2 ms grid.
    assert!(ours.rows.len() > 5900, "{}", ours.rows.len());
}

#[test]
fn replay_matches_with_switches_and_a_parameter_file() {
    let scratch = Scratch::new("replay-switches");
    let params = scratch.path("p.json");
    std::fs::write(
        &params,
        r#"{"zeta_low": 0.4, "zeta_high": 1.5, "k2": 2.0, "f_min": -30}"#,
    )
    .expect("write params");
    let p = params.to_str().expect("utf8 path");
    for extra in [
        vec!["--bap", "off"],
        vec!["--damping", "low"],
        vec!["--damping", "high", "--bap", "on"],
        vec!["--params", p],
    ] {
        let (ours, reference) = replay_both(&scratch, &extra);
        compare(&ours, &reference);
    }
}

fn replay_error(scratch: &Scratch, input: &str, extra: &[&str]) -> String {
    let path = scratch.path("in.csv");
    std::fs::write(&path, input).expect("write input");
    let out = run(tandem()
        .args(["replay", "--input"])
        .arg(&path)
        .arg("--output")
        .arg(scratch.path("out.csv"))
        .args(extra));
    assert!(!out.status.success(), "should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

const HEADER: &str = "time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n";

#[test]
fn replay_input_errors_name_what_is_wrong() {
    let scratch = Scratch::new("replay-errors");
    let e = replay_error(&scratch, "time(sec),f_x(N),f_y(N),f_1(N)\n0,0,0,0\n", &[]);
    assert!(e.contains("missing column `tau_z(Nm)`"), "{e}");
    let e = replay_error(
        &scratch,
        &format!("{HEADER}0,0,0,0,0,0,0,0\n0.1,0,0,0,0,abc,0,0\n"),
        &[],
    );
    assert!(
        e.contains("row 2, column `f_2(N)`: `abc` is not a finite number"),
        "{e}"
    );
    let e = replay_error(
        &scratch,
        &format!("{HEADER}0.2,0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0,0\n"),
        &[],
    );
    assert!(
        e.contains("row 2") && e.contains("does not increase"),
        "{e}"
    );
    let params = scratch.path("bad.json");
    std::fs::write(&params, r#"{"mass_xy": -2}"#).expect("write");
    let good = format!("{HEADER}0,0,0,0,0,0,0,0\n");
    let e = replay_error(
        &scratch,
        &good,
        &["--params", params.to_str().expect("utf8")],
    );
    assert!(e.contains("mass_xy") && e.contains("> 0"), "{e}");
    std::fs::write(&params, r#"{"masss": 2}"#).expect("write");
    let e = replay_error(
        &scratch,
        &good,
        &["--params", params.to_str().expect("utf8")],
    );
    assert!(e.contains("unknown field `masss`"), "{e}");
    assert!(
        !scratch.path("out.csv").exists(),
        "nothing written on bad input"
    );
}
