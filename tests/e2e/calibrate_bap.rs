//! `tandem calibrate bap`: ŝ, b̂, τ̂ of the predictive BAP fitted
//! to a log, the patch it writes accepted by the server's rules, and a log
//! it cannot use (no dt column, or one that does not excite the fit)
//! refused, nothing written.

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

use crate::support::{Scratch, run, tandem};

/// A BAP-off arc with the robot lagging its command by 0.1 s, sampled at
/// 50 Hz: the log `tandem calibrate bap` reads.
fn lagging_arc(scratch: &Scratch) -> PathBuf {
    let csv = scratch.path("arc.csv");
    lagging_arc_at(scratch, &csv);
    csv
}

/// [`lagging_arc`] written to `csv` (the server's test puts it among its
/// recordings).
pub(crate) fn lagging_arc_at(scratch: &Scratch, csv: &Path) {
    let scenario = scratch.path("lag.json");
    std::fs::write(&scenario, r#"{"robot_lag_s": 0.1}"#).expect("write");
    let out = run(tandem()
        .args([
            "sim",
            "--scenario",
            "arc",
            "--bap",
            "off",
            "--sensor-hz",
            "50",
        ])
        .arg("--scenario-file")
        .arg(&scenario)
        .arg("--output")
        .arg(csv));
    assert!(
        out.status.success(),
        "tandem sim: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `tandem calibrate bap [extra] --trial LOG --output bap.json`: its
/// output and the patch's path.
fn calibrate_with(scratch: &Scratch, extra: &[&str], log: &Path) -> (Output, PathBuf) {
    let patch_path = scratch.path("bap.json");
    let out = run(tandem()
        .args(["calibrate", "bap"])
        .args(extra)
        .arg("--trial")
        .arg(log)
        .arg("--output")
        .arg(&patch_path));
    (out, patch_path)
}

fn calibrate(scratch: &Scratch, log: &Path) -> (Output, PathBuf) {
    calibrate_with(scratch, &[], log)
}

/// A log of a robot lagging its command by `tau` (the lag model of
/// docs/controller.md) while the command turns it back and forth, and a
/// cup whose chambers follow δ = 800·(θ_ℓ − θ_h) + 60·(ω_ℓ − ω_h) for a
/// person turning at 0.3 rad/s, sampled at 50 Hz: the columns the fit reads.
fn turning_log(path: &Path, tau: f64) {
    use tandem_core::barrier::predictive::{BapPredictor, HEADING_DIRECTION, PredictorGains};
    let g = PredictorGains {
        s_hat: 1.0,
        b_hat: 0.0,
        tau_hat: tau,
    };
    let mut robot = BapPredictor::default();
    let mut text =
        String::from("time(sec),dt(sec),omega_z(rad/s),f_1(N),f_2(N),f_3(N),f_4(N),detached\n");
    let mut held = [0.0; 4];
    for k in 0..5000u32 {
        let t = f64::from(k) * 0.002;
        if k % 10 == 0 {
            let delta = 800.0 * (robot.theta_lag - 0.3 * t) + 60.0 * (robot.omega_lag - 0.3);
            held = std::array::from_fn(|i| -20.0 + HEADING_DIRECTION[i] * delta);
        }
        let omega = 0.3 + 0.6 * (2.1 * t).sin() + 0.3 * (5.3 * t).cos();
        text.push_str(&format!(
            "{t},0.002,{omega},{},{},{},{},0\n",
            held[0], held[1], held[2], held[3]
        ));
        robot.follow_command(omega, 0.002, &g);
    }
    std::fs::write(path, text).expect("write");
}

#[test]
fn a_turning_log_gives_its_constants_and_a_patch_the_server_takes() {
    let scratch = Scratch::new("calibrate-bap");
    let csv = scratch.path("turning.csv");
    turning_log(&csv, 0.12);
    let (out, patch_path) = calibrate(&scratch, &csv);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("s_hat ="), "{stdout}");
    let patch: Value =
        serde_json::from_str(&std::fs::read_to_string(&patch_path).expect("the patch"))
            .expect("JSON");
    let num = |k: &str| patch[k].as_f64().unwrap_or_else(|| panic!("{k}: {patch}"));
    // τ̂ on the fit's 10 ms grid; ŝ and b̂ those of the log's cup.
    assert!((num("tau_hat") - 0.12).abs() < 0.011, "{patch}");
    assert!((num("s_hat") - 800.0).abs() < 40.0, "{patch}");
    assert!((num("b_hat") - 60.0).abs() < 15.0, "{patch}");
    // The patch is one the server's rules take, with predictive on.
    let mut body = patch.clone();
    body["bap_mode"] = "predictive".into();
    let params = tandem_core::params::Params::default()
        .patched_from_json(&body.to_string())
        .unwrap_or_else(|e| panic!("{body}: {e:?}"));
    assert_eq!(params.tau_hat.to_bits(), num("tau_hat").to_bits());
}

/// A plain BAP-off arc turns the robot one way only: the regression
/// explains little of it, and the CLI says so instead of writing a patch
/// that would drive the barrier (before, it clamped such a fit to
/// ŝ = 1e5, b̂ = 0.01 and wrote it).
#[test]
fn an_arc_that_does_not_excite_the_fit_is_refused_and_nothing_is_written() {
    let scratch = Scratch::new("calibrate-bap-arc");
    let csv = lagging_arc(&scratch);
    let (out, patch_path) = calibrate(&scratch, &csv);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("is not a model of the cup"), "{stderr}");
    assert!(stderr.contains("nothing written"), "{stderr}");
    assert!(!patch_path.exists());
}

#[test]
fn a_log_without_the_ticks_dt_is_refused_naming_the_column() {
    let scratch = Scratch::new("calibrate-bap-bad");
    let csv = lagging_arc(&scratch);
    // The authors' 18 columns only (their own logs have no dt(sec)).
    let text = std::fs::read_to_string(&csv).expect("log");
    let short: String = text
        .lines()
        .map(|l| l.split(',').take(18).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    let authors = scratch.path("authors.csv");
    std::fs::write(&authors, short).expect("write");
    let (out, patch_path) = calibrate(&scratch, &authors);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("dt(sec)"), "{stderr}");
    assert!(!patch_path.exists(), "nothing written");
}

/// `--tau-hat` outside the parameter's own envelope is refused naming the
/// field and its rule, before any fit; nothing is written.
#[test]
fn a_tau_hat_outside_its_envelope_is_refused_naming_the_field() {
    let scratch = Scratch::new("calibrate-bap-tau");
    let csv = scratch.path("turning.csv");
    turning_log(&csv, 0.12);
    for bad in ["0.001", "NaN", "5"] {
        let (out, patch_path) = calibrate_with(&scratch, &["--tau-hat", bad], &csv);
        assert!(!out.status.success(), "{bad}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("`tau_hat`"), "{bad}: {stderr}");
        assert!(stderr.contains("nothing fitted"), "{bad}: {stderr}");
        assert!(!patch_path.exists(), "{bad}: nothing written");
    }
    // At the log's own lag the fit is made there and written.
    let (out, patch_path) = calibrate_with(&scratch, &["--tau-hat", "0.12"], &csv);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let patch: Value =
        serde_json::from_str(&std::fs::read_to_string(&patch_path).expect("the patch"))
            .expect("JSON");
    assert_eq!(patch["tau_hat"].as_f64(), Some(0.12), "{patch}");
    let s_hat = patch["s_hat"].as_f64().expect("s_hat");
    assert!((s_hat - 800.0).abs() < 20.0, "{patch}");
}
