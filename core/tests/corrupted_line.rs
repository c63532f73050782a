//! No single corrupted MIGHTY line — one character
//! dropped, duplicated or changed anywhere — commands more than 0.05 m/s or
//! 0.05 rad/s with the cup at rest (DESIGN §8). The whole pure path runs:
//! `parse_line` → `Calibration::chamber_forces` → `WrenchMap` → the
//! plausibility gate → the `Supervisor` (running, paper defaults, 2 ms
//! ticks), with the sensor's 10 Hz sample-and-hold, good lines before and
//! after the corrupted one. A line that does not parse is dropped, so the
//! previous sample stays held, as on the serial link.

use proptest::prelude::*;
use tandem_core::control::{ControlRequest, Supervisor, SupervisorConfig, SupervisorInput};
use tandem_core::mighty::plausibility::{PlausibilityConfig, PlausibilityGate, Verdict};
use tandem_core::mighty::{Calibration, Pressures, WrenchMap, format_line, parse_line};
use tandem_core::params::Params;

const DT_S: f64 = 0.002;
/// 10 Hz: a new line every 50 ticks.
const TICKS_PER_SAMPLE: usize = 50;
/// The velocity goal (m/s and rad/s).
const BOUND: f64 = 0.05;

/// The resting line: every chamber on its bias at p_v = 300 (the hostile test's
/// `1116.31,1120.29,300.00,1111.81,1115.44`).
fn resting_line() -> String {
    let cal = Calibration::default();
    let line = format_line(&Pressures {
        chambers: std::array::from_fn(|i| cal.a[i] * 300.0 + cal.b[i]),
        vacuum: 300.0,
    });
    line.trim_end().to_owned()
}

/// The held sample as the go1 backend hands it over: forces, wrench, the
/// gate's verdict, and the vacuum flag only from an accepted sample.
#[derive(Clone, Copy)]
struct Held {
    f: [f64; 4],
    u_h: [f64; 3],
    verdict: Verdict,
    detached: bool,
}

/// Runs `lines` (one per 100 ms) through the pipeline; returns the largest
/// |v_x|, |v_y| and |ω| commanded on any tick, and the verdicts.
fn run(lines: &[String]) -> ([f64; 3], Vec<Verdict>) {
    let cal = Calibration::default();
    let map = WrenchMap::default();
    let mut gate = PlausibilityGate::new(PlausibilityConfig::default()).expect("valid");
    let mut sup = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    sup.request(ControlRequest::Start).expect("idle → running");
    let mut held: Option<Held> = None;
    let mut peak = [0.0f64; 3];
    let mut verdicts = Vec::new();
    for line in lines {
        if let Ok(p) = parse_line(line) {
            let f = cal.chamber_forces(&p);
            let u_h = map.apply(&f);
            let verdict = gate.check(&p, &f, &u_h);
            verdicts.push(verdict);
            held = Some(Held {
                f,
                u_h,
                verdict,
                detached: verdict.is_accepted() && cal.vacuum_lost(&p),
            });
        }
        let h = held.expect("the first line is good");
        for _ in 0..TICKS_PER_SAMPLE {
            let out = sup.tick(&SupervisorInput {
                u_h: h.u_h,
                f: h.f,
                dt_s: DT_S,
                detached: h.detached,
                sensor_verdict: h.verdict,
                ..SupervisorInput::default()
            });
            for (p, v) in peak.iter_mut().zip(out.command.velocity_body) {
                assert!(v.is_finite());
                *p = p.max(v.abs());
            }
        }
    }
    (peak, verdicts)
}

/// 0.5 s of rest, the corrupted line, 1.5 s of rest.
fn around(corrupted: &str) -> Vec<String> {
    let rest = resting_line();
    let mut lines = vec![rest.clone(); 5];
    lines.push(corrupted.to_owned());
    lines.extend(std::iter::repeat_n(rest, 15));
    lines
}

/// One character dropped (0), duplicated (1) or replaced by `c` (2).
fn corrupt(line: &str, kind: u8, pos: usize, c: char) -> String {
    let mut chars: Vec<char> = line.chars().collect();
    let i = pos % chars.len();
    match kind {
        0 => {
            chars.remove(i);
        }
        1 => chars.insert(i, chars[i]),
        _ => chars[i] = c,
    }
    chars.into_iter().collect()
}

fn assert_bounded(corrupted: &str) -> [f64; 3] {
    let (peak, verdicts) = run(&around(corrupted));
    assert!(
        peak.iter().all(|p| *p <= BOUND),
        "`{corrupted}` commanded {peak:?} (verdicts {verdicts:?})"
    );
    // One bad line never halts: the good lines after it are accepted.
    assert!(
        verdicts[verdicts.len() - 15..]
            .iter()
            .all(|v| v.is_accepted()),
        "`{corrupted}`: {verdicts:?}"
    );
    peak
}

#[test]
fn the_hostile_tests_line_holds_zero() {
    assert_eq!(resting_line(), "1116.31,1120.29,300.00,1111.81,1115.44");
    let (peak, verdicts) = run(&around("116.31,1120.29,300.00,1111.81,1115.44"));
    assert!(
        peak.iter().all(|p| *p == 0.0),
        "rejected: nothing moves: {peak:?}"
    );
    assert!(!verdicts[5].is_accepted());
}

#[test]
fn every_single_character_corruption_stays_within_the_bound() {
    let rest = resting_line();
    let alphabet: Vec<char> = (' '..='~').collect();
    let mut worst = ([0.0f64; 3], String::new());
    let mut cases = 0;
    for pos in 0..rest.len() {
        let mut variants = vec![corrupt(&rest, 0, pos, ' '), corrupt(&rest, 1, pos, ' ')];
        variants.extend(alphabet.iter().map(|c| corrupt(&rest, 2, pos, *c)));
        for bad in variants {
            let peak = assert_bounded(&bad);
            if peak[0].max(peak[2]) > worst.0[0].max(worst.0[2]) {
                worst = (peak, bad.clone());
            }
            cases += 1;
        }
    }
    eprintln!(
        "{cases} corrupted lines; the worst, `{}`, commanded |v| {:?}",
        worst.1, worst.0
    );
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_random_single_character_corruption_stays_within_the_bound(
        kind in 0u8..3,
        pos in 0usize..64,
        c in prop_oneof![proptest::char::range('0', '9'), Just('.'), Just(','), Just('-'), Just('e'), any::<char>()],
    ) {
        let bad = corrupt(&resting_line(), kind, pos, c);
        assert_bounded(&bad);
    }
}
