//! `tandem calibrate bias|scale` recover known a_i, b_i and c within 1%
//! from synthetic noisy recordings (paper Remark 2, DESIGN §4).

use std::fmt::Write as _;

use crate::support::{Scratch, run, tandem};

const TRUE_A: [f64; 4] = [-0.12, -0.135, -0.16, -0.145];
const TRUE_B: [f64; 4] = [1150.0, 1158.5, 1163.25, 1170.0];
const TRUE_C: f64 = 0.39;
const MASS_KG: f64 = 2.5;
const G: f64 = 9.806_65;

/// xorshift64 in [−0.5, 0.5): deterministic noise without an RNG crate.
struct Noise(u64);
impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        let unit = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
        unit - 0.5
    }
}

/// Rows of (p1..p4, p_v) with the given load residual on every chamber.
fn samples(n: usize, residual: f64, seed: u64) -> Vec<([f64; 4], f64)> {
    let mut noise = Noise(seed);
    (0..n)
        .map(|k| {
            let pv = 250.0 + 230.0 * (k as f64 / n as f64) + 0.5 * noise.next();
            let p =
                std::array::from_fn(|i| TRUE_A[i] * pv + TRUE_B[i] + residual + 4.0 * noise.next());
            (p, pv)
        })
        .collect()
}

fn read_json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("json")
}

fn within_one_percent(got: f64, truth: f64, what: &str) {
    assert!(
        (got - truth).abs() <= 0.01 * truth.abs(),
        "{what}: fitted {got}, true {truth}"
    );
}

#[test]
fn bias_then_scale_recover_the_true_calibration() {
    let scratch = Scratch::new("calibrate");
    // No load, in the authors' recorder's wire order, with a time column.
    let mut noload = String::from("time(sec),p3,p4,p5,p1,p2\n");
    for (k, (p, pv)) in samples(3000, 0.0, 0x1234_5678).iter().enumerate() {
        let t = k as f64 * 0.1;
        writeln!(
            noload,
            "{t:.1},{:.2},{:.2},{pv:.2},{:.2},{:.2}",
            p[2], p[3], p[0], p[1]
        )
        .expect("fmt");
    }
    // A few lost-vacuum rows, which the fit must leave out.
    noload.push_str("300.0,1000,1000,900,1000,1000\n");
    let noload_path = scratch.path("noload.csv");
    std::fs::write(&noload_path, noload).expect("write");
    let bias_path = scratch.path("bias.json");
    let out = run(tandem()
        .args(["calibrate", "bias", "--input"])
        .arg(&noload_path)
        .arg("--output")
        .arg(&bias_path));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("R²"), "{stdout}");
    assert!(stdout.contains("dropped 1 of 3001"), "{stdout}");
    let bias = read_json(&bias_path);
    for i in 0..4 {
        within_one_percent(
            bias["a"][i].as_f64().expect("a"),
            TRUE_A[i],
            &format!("a{}", i + 1),
        );
        within_one_percent(
            bias["b"][i].as_f64().expect("b"),
            TRUE_B[i],
            &format!("b{}", i + 1),
        );
    }

    // The mass pulls the cup: every chamber in tension by m g / 4.
    let residual = -(MASS_KG * G / 4.0) / TRUE_C;
    let mut weight = String::from("p1,p2,p3,p4,p5\n");
    for (p, pv) in samples(400, residual, 0x9E37_79B9) {
        writeln!(
            weight,
            "{:.2},{:.2},{:.2},{:.2},{pv:.2}",
            p[0], p[1], p[2], p[3]
        )
        .expect("fmt");
    }
    let weight_path = scratch.path("weight.csv");
    std::fs::write(&weight_path, weight).expect("write");
    let cal_path = scratch.path("cal.json");
    let out = run(tandem()
        .args(["calibrate", "scale", "--input"])
        .arg(&weight_path)
        .args(["--mass", &MASS_KG.to_string(), "--bias"])
        .arg(&bias_path)
        .arg("--output")
        .arg(&cal_path));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cal = read_json(&cal_path);
    within_one_percent(cal["c"].as_f64().expect("c"), TRUE_C, "c");
    assert_eq!(cal["a"], bias["a"], "the bias is kept");
    assert_eq!(cal["b"], bias["b"]);
    assert_eq!(cal["dead_zone"].as_f64(), Some(5.0));
}

#[test]
fn bad_input_names_the_problem_and_writes_nothing() {
    let scratch = Scratch::new("calibrate-bad");
    let input = scratch.path("bad.csv");
    std::fs::write(&input, "p1,p2,p3,p4\n1,2,3,4\n").expect("write");
    let output = scratch.path("cal.json");
    let out = run(tandem()
        .args(["calibrate", "bias", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(&output));
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("`p5`"), "{stderr}");
    assert!(!output.exists());

    let flat = scratch.path("flat.csv");
    std::fs::write(
        &flat,
        "p1,p2,p3,p4,p5\n1,2,3,4,300\n1,2,3,4,300\n1,2,3,4,300\n",
    )
    .expect("write");
    let out = run(tandem()
        .args(["calibrate", "scale", "--mass", "-1", "--input"])
        .arg(&flat)
        .arg("--output")
        .arg(&output));
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("mass"));
    assert!(!output.exists());
}
