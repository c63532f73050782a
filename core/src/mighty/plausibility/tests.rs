//! The gate's rules one by one, the confirmation of real steps and ramps,
//! the halt after a run of rejections, and that nothing panics on any line.

use super::*;
use crate::mighty::{Calibration, WrenchMap, parse_line};
use proptest::prelude::*;

/// A sample through the real calibration and wrench map, with the vacuum at
/// 300 and chamber forces `f` (N) outside the dead-zone or exactly zero.
fn sample(f: [f64; 4]) -> (Pressures, [f64; 4], [f64; 3]) {
    let cal = Calibration::default();
    let vacuum = 300.0;
    let pressures = Pressures {
        chambers: std::array::from_fn(|i| cal.a[i] * vacuum + cal.b[i] + f[i] / cal.c),
        vacuum,
    };
    let forces = cal.chamber_forces(&pressures);
    (pressures, forces, WrenchMap::default().apply(&forces))
}

fn check(gate: &mut PlausibilityGate, s: &(Pressures, [f64; 4], [f64; 3])) -> Verdict {
    gate.check(&s.0, &s.1, &s.2)
}

fn gate() -> PlausibilityGate {
    PlausibilityGate::new(PlausibilityConfig::default()).expect("defaults are valid")
}

fn rejected(reason: RejectReason, field: SampleField) -> Verdict {
    Verdict::Rejected(Rejection { reason, field })
}

fn pull(total_n: f64) -> (Pressures, [f64; 4], [f64; 3]) {
    sample([-total_n / 4.0; 4])
}

#[test]
fn defaults_validate_and_every_rule_names_its_field() {
    assert_eq!(PlausibilityConfig::default().validate(), Ok(()));
    assert_eq!(PlausibilityGate::default(), gate());
    let bad = [
        (
            PlausibilityConfig {
                chamber_pressure_min: 2000.0,
                ..PlausibilityConfig::default()
            },
            "chamber_pressure_min",
        ),
        (
            PlausibilityConfig {
                vacuum_pressure_max: f64::NAN,
                ..PlausibilityConfig::default()
            },
            "vacuum_pressure_min",
        ),
        (
            PlausibilityConfig {
                force_jump_n: 0.0,
                ..PlausibilityConfig::default()
            },
            "force_jump_n",
        ),
        (
            PlausibilityConfig {
                torque_jump_nm: f64::INFINITY,
                ..PlausibilityConfig::default()
            },
            "torque_jump_nm",
        ),
        (
            PlausibilityConfig {
                halt_after_rejections: 0,
                ..PlausibilityConfig::default()
            },
            "halt_after_rejections",
        ),
    ];
    for (config, field) in bad {
        let e = PlausibilityGate::new(config).expect_err("invalid");
        assert_eq!(e.field, field, "{e}");
    }
    let parsed: Result<PlausibilityConfig, _> = serde_json::from_str(r#"{"jump": 3}"#);
    assert!(parsed.is_err(), "unknown keys are refused");
    let parsed: PlausibilityConfig =
        serde_json::from_str(r#"{"force_jump_n": 3.0}"#).expect("partial");
    assert_eq!(parsed.force_jump_n, 3.0);
    assert_eq!(
        parsed.vacuum_jump,
        PlausibilityConfig::default().vacuum_jump
    );
}

#[test]
fn a_resting_stream_and_slow_changes_pass() {
    let mut g = gate();
    for k in 0..50 {
        // A pull growing by 2 N per sample: well within 5 N per sample.
        // Beyond the dead-zone (a chamber's first 2.1 N read 0).
        let v = check(&mut g, &pull(12.0 + 2.0 * f64::from(k)));
        assert_eq!(v, Verdict::Accepted, "sample {k}");
    }
    assert_eq!(g.counts().accepted, 50);
    assert_eq!(g.counts().rejected(), 0);
}

#[test]
fn non_finite_values_are_rejected_naming_the_field() {
    let mut g = gate();
    let (mut p, f, u) = pull(0.0);
    p.chambers[2] = f64::NAN;
    assert_eq!(
        g.check(&p, &f, &u),
        rejected(RejectReason::NonFinite, SampleField::P3)
    );
    let (p, mut f, u) = pull(0.0);
    f[0] = f64::INFINITY;
    assert_eq!(
        g.check(&p, &f, &u),
        rejected(RejectReason::NonFinite, SampleField::F1)
    );
    let (p, f, mut u) = pull(0.0);
    u[2] = f64::NAN;
    // Three in a row: the third is the halt.
    assert_eq!(
        g.check(&p, &f, &u),
        Verdict::Implausible(Rejection {
            reason: RejectReason::NonFinite,
            field: SampleField::TauZ
        })
    );
    assert_eq!(g.counts().by_reason[RejectReason::NonFinite.index()], 3);
}

#[test]
fn pressures_outside_the_range_are_rejected() {
    let mut g = gate();
    // The hostile test's line: `116.31` for `1116.31` in p3.
    let p = parse_line("116.31,1120.29,300.00,1111.81,1115.44").expect("parses");
    let cal = Calibration::default();
    let f = cal.chamber_forces(&p);
    let u = WrenchMap::default().apply(&f);
    assert_eq!(
        g.check(&p, &f, &u),
        rejected(RejectReason::Range, SampleField::P3)
    );
    let p = parse_line("1116.31,1120.29,3000.00,1111.81,1115.44").expect("parses");
    let f = cal.chamber_forces(&p);
    let u = WrenchMap::default().apply(&f);
    assert_eq!(
        g.check(&p, &f, &u),
        rejected(RejectReason::Range, SampleField::PV)
    );
    assert_eq!(g.counts().by_field[SampleField::P3.index()], 1);
    assert_eq!(g.counts().by_field[SampleField::PV.index()], 1);
    assert_eq!(
        g.counts().last,
        Some(Rejection {
            reason: RejectReason::Range,
            field: SampleField::PV
        })
    );
}

#[test]
fn forces_beyond_the_bound_are_rejected() {
    let mut g = gate();
    let s = sample([0.0, 0.0, 0.0, 160.0]);
    assert_eq!(
        check(&mut g, &s),
        rejected(RejectReason::ForceBound, SampleField::F4)
    );
}

#[test]
fn a_jump_is_rejected_and_the_next_good_sample_passes() {
    let mut g = gate();
    assert!(check(&mut g, &pull(0.0)).is_accepted());
    // One chamber 4.5 N more: f_x moves 4.5 N (within 5 N).
    assert!(check(&mut g, &sample([0.0, 0.0, 4.5, 0.0])).is_accepted());
    assert!(check(&mut g, &pull(0.0)).is_accepted());
    // 6 N on one chamber: f_x moves 6 N.
    assert_eq!(
        check(&mut g, &sample([6.0, 0.0, 0.0, 0.0])),
        rejected(RejectReason::Jump, SampleField::FX)
    );
    // Back at rest: agrees with the last accepted sample.
    assert!(check(&mut g, &pull(0.0)).is_accepted());
    assert_eq!(g.counts().confirmed, 0);
    // A yaw moment step of 1 N·m (chambers ±17.9 N, Σf unchanged).
    let turn = 1.0 / (2.0 * 0.028);
    let yaw = sample([turn, -turn, -turn, turn]);
    assert_eq!(
        check(&mut g, &yaw).rejection().map(|r| r.reason),
        Some(RejectReason::Jump)
    );
    // p_v alone: 300 → 380 moves the bias by ≈ 12 (forces ≈ 5 N each).
    let mut g = gate();
    assert!(check(&mut g, &pull(0.0)).is_accepted());
    let (mut p, _, _) = pull(0.0);
    p.vacuum = 360.0;
    let cal = Calibration::default();
    let f = cal.chamber_forces(&p);
    let v = g.check(&p, &f, &WrenchMap::default().apply(&f));
    assert_eq!(v, rejected(RejectReason::Jump, SampleField::PV), "{f:?}");
}

#[test]
fn a_real_step_is_confirmed_by_the_next_sample() {
    let mut g = gate();
    check(&mut g, &pull(0.0));
    // The person pulls 20 N at once, and keeps pulling.
    assert!(matches!(
        check(&mut g, &pull(20.0)),
        Verdict::Rejected(Rejection {
            reason: RejectReason::Jump,
            ..
        })
    ));
    assert_eq!(check(&mut g, &pull(20.5)), Verdict::Accepted);
    assert_eq!(g.counts().confirmed, 1);
    assert_eq!(g.counts().consecutive, 0);
    // And the new level is the reference from now on.
    assert_eq!(check(&mut g, &pull(20.0)), Verdict::Accepted);
    assert_eq!(g.counts().confirmed, 1);
}

#[test]
fn a_steady_ramp_costs_one_rejected_sample() {
    let mut g = gate();
    check(&mut g, &pull(0.0));
    let verdicts: Vec<Verdict> = (1..=8)
        .map(|k| check(&mut g, &pull(9.0 * f64::from(k))))
        .collect();
    assert!(!verdicts[0].is_accepted(), "9 N in one sample: rejected");
    assert!(
        verdicts[1..].iter().all(|v| v.is_accepted()),
        "then the straight line is confirmed: {verdicts:?}"
    );
}

#[test]
fn a_range_rejection_confirms_nothing() {
    let mut g = gate();
    check(&mut g, &pull(0.0));
    let far = sample([0.0, 0.0, 0.0, 140.0]);
    assert!(!check(&mut g, &far).is_accepted(), "jump");
    let beyond = sample([0.0, 0.0, 0.0, 160.0]);
    assert!(!check(&mut g, &beyond).is_accepted(), "bound");
    // Agrees with the rejected jump two samples back, not the one before.
    assert_eq!(
        check(&mut g, &far),
        Verdict::Implausible(Rejection {
            reason: RejectReason::Jump,
            field: SampleField::F4
        })
    );
}

#[test]
fn a_run_of_rejections_is_implausible_until_a_good_sample() {
    let mut g = gate();
    check(&mut g, &pull(0.0));
    // Every other sample far away: none agrees with its predecessor.
    let far = [pull(40.0), pull(-40.0), pull(40.0), pull(-40.0)];
    let verdicts: Vec<Verdict> = far.iter().map(|s| check(&mut g, s)).collect();
    assert!(matches!(verdicts[0], Verdict::Rejected(_)));
    assert!(matches!(verdicts[1], Verdict::Rejected(_)));
    assert!(matches!(verdicts[2], Verdict::Implausible(_)));
    assert!(matches!(verdicts[3], Verdict::Implausible(_)));
    assert_eq!(g.counts().halts, 1, "one run, one halt");
    assert_eq!(g.counts().consecutive, 4);
    assert_eq!(check(&mut g, &pull(0.0)), Verdict::Accepted);
    assert_eq!(g.counts().consecutive, 0);
    assert_eq!(g.counts().rejected(), 4);
    // After `forget` a sample far from the old reference passes.
    g.forget();
    assert_eq!(check(&mut g, &pull(40.0)), Verdict::Accepted);
}

/// One character dropped, duplicated or replaced at `pos` (mod length).
fn corrupt(line: &str, kind: u8, pos: usize, c: char) -> String {
    let mut chars: Vec<char> = line.chars().collect();
    let i = pos % chars.len();
    match kind % 3 {
        0 => {
            chars.remove(i);
        }
        1 => chars.insert(i, chars[i]),
        _ => chars[i] = c,
    }
    chars.into_iter().collect()
}

proptest! {
    #[test]
    fn parse_line_and_the_gate_never_panic_on_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..160)) {
        let text = String::from_utf8_lossy(&bytes);
        let mut g = gate();
        if let Ok(p) = parse_line(&text) {
            let cal = Calibration::default();
            let f = cal.chamber_forces(&p);
            let _ = g.check(&p, &f, &WrenchMap::default().apply(&f));
        }
    }

    #[test]
    fn parse_line_never_panics_on_number_like_text(text in "[-+0-9.,eEinfNa \r\n]{0,80}") {
        if let Ok(p) = parse_line(&text) {
            prop_assert!(p.vacuum.is_finite() && p.chambers.iter().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn the_gate_never_panics_and_counts_every_sample(
        values in proptest::collection::vec(proptest::array::uniform12(prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY), any::<f64>(), -2000.0f64..2000.0
        ]), 1..40),
    ) {
        let mut g = gate();
        for v in &values {
            let p = Pressures { chambers: [v[0], v[1], v[2], v[3]], vacuum: v[4] };
            let verdict = g.check(&p, &[v[5], v[6], v[7], v[8]], &[v[9], v[10], v[11]]);
            if v.iter().any(|x| !x.is_finite()) {
                prop_assert_eq!(verdict.rejection().map(|r| r.reason), Some(RejectReason::NonFinite));
            }
        }
        let c = g.counts();
        prop_assert_eq!(c.accepted + c.rejected(), values.len() as u64);
        prop_assert_eq!(c.by_field.iter().sum::<u64>(), c.rejected());
    }

    #[test]
    fn one_corrupted_resting_line_never_passes_with_a_large_change(
        kind in 0u8..3, pos in 0usize..64, c in proptest::char::range(' ', '~'),
    ) {
        let cal = Calibration::default();
        let rest = crate::mighty::format_line(&Pressures {
            chambers: std::array::from_fn(|i| cal.a[i] * 300.0 + cal.b[i]),
            vacuum: 300.0,
        });
        let good = parse_line(&rest).expect("rest parses");
        let map = WrenchMap::default();
        let f0 = cal.chamber_forces(&good);
        let mut g = gate();
        prop_assert!(g.check(&good, &f0, &map.apply(&f0)).is_accepted());
        let bad = corrupt(rest.trim_end(), kind, pos, c);
        if let Ok(p) = parse_line(&bad) {
            let f = cal.chamber_forces(&p);
            let u = map.apply(&f);
            if g.check(&p, &f, &u).is_accepted() {
                let cfg = PlausibilityConfig::default();
                prop_assert!(u[0].abs() <= cfg.force_jump_n && u[2].abs() <= cfg.torque_jump_nm, "{bad}: {u:?}");
            }
        }
        // The good line after it always passes.
        prop_assert!(g.check(&good, &f0, &map.apply(&f0)).is_accepted());
    }
}

#[test]
fn the_simulators_scenarios_pass_the_force_rules() {
    use crate::params::Params;
    use crate::sim::{Scenario, ScenarioKind, run_scenario};
    for kind in [ScenarioKind::Translate, ScenarioKind::Arc] {
        let mut g = gate();
        run_scenario(&Scenario::new(kind), Params::default(), |_, s| {
            if s.new_sample {
                let v = g.check_forces(&s.f_n, &s.u_h);
                assert!(v.is_accepted(), "{kind:?}: {v:?} for {s:?}");
            }
        })
        .expect("runs");
        assert!(g.counts().accepted > 100, "{kind:?}");
    }
    // Only those: a non-finite or out-of-bound force is still refused.
    let mut g = gate();
    assert_eq!(
        g.check_forces(&[0.0, f64::NAN, 0.0, 0.0], &[0.0; 3]),
        rejected(RejectReason::NonFinite, SampleField::F2)
    );
    assert_eq!(
        g.check_forces(&[0.0, 0.0, -151.0, 0.0], &[151.0, 0.0, 0.0]),
        rejected(RejectReason::ForceBound, SampleField::F3)
    );
    // No jump rule: 0 → 40 N per chamber at once is accepted.
    assert_eq!(
        g.check_forces(&[40.0; 4], &[-160.0, 0.0, 0.0]),
        Verdict::Accepted
    );
}

#[test]
fn a_wrench_only_sample_meets_the_wrench_rules() {
    let mut g = gate();
    assert_eq!(g.check_wrench(&[1.0, 0.0, 0.0]), Verdict::Accepted);
    assert_eq!(g.check_wrench(&[3.0, -1.0, 0.1]), Verdict::Accepted);
    // One spike of 40 N: a jump, refused.
    assert_eq!(
        g.check_wrench(&[43.0, -1.0, 0.1]),
        rejected(RejectReason::Jump, SampleField::FX)
    );
    // Back where it was: accepted; then a real step, confirmed by its
    // second sample.
    assert_eq!(g.check_wrench(&[3.0, -1.0, 0.1]), Verdict::Accepted);
    assert_eq!(
        g.check_wrench(&[3.0, -1.0, 2.0]),
        rejected(RejectReason::Jump, SampleField::TauZ)
    );
    assert_eq!(g.check_wrench(&[3.0, -1.0, 2.0]), Verdict::Accepted);
    assert_eq!(
        g.check_wrench(&[f64::NAN, 0.0, 0.0]),
        rejected(RejectReason::NonFinite, SampleField::FX)
    );
    // A run of refusals halts as for a MIGHTY sample.
    let mut last = Verdict::Accepted;
    for _ in 0..3 {
        last = g.check_wrench(&[0.0, f64::INFINITY, 0.0]);
    }
    assert!(matches!(last, Verdict::Implausible(_)), "{last:?}");
}
