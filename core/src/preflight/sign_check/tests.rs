//! The sign check against a person who follows the prompts, on a cup
//! wired right and on each fault the stand-in cup can inject.

use super::*;
use crate::protocol::preflight::CheckStatus;
use crate::sim::cup;

/// How the cup is wired (the stand-in cup's faults).
#[derive(Clone, Copy, Default)]
struct Wiring {
    mirror_fx: bool,
    swap: Option<(usize, usize)>,
    dead: Option<usize>,
    /// The controller's velocity goes against the force.
    backwards_controller: bool,
}

/// The person's (pull, turn) at time t: rest, push, let go, pull left
/// (a counter-clockwise moment at the cup), let go, twist clockwise.
fn person(t: f64) -> (f64, f64) {
    match t {
        t if t < 2.5 => (0.0, 0.0),
        t if t < 6.0 => (15.0, 0.0),
        t if t < 7.0 => (0.0, 0.0),
        t if t < 10.5 => (0.0, 0.8),
        t if t < 11.5 => (0.0, 0.0),
        t if t < 15.0 => (0.0, -0.8),
        _ => (0.0, 0.0),
    }
}

fn sample(t: f64, w: Wiring, map: &WrenchMap) -> SignSample {
    let (pull, turn) = person(t);
    let pull = if w.mirror_fx { -pull } else { pull };
    let mut f = cup::chamber_forces(pull, turn, 0.0);
    if let Some((a, b)) = w.swap {
        f.swap(a, b);
    }
    if let Some(i) = w.dead {
        f[i] = 0.0;
    }
    let u_h = map.apply(&f);
    let gain = if w.backwards_controller { -0.02 } else { 0.02 };
    SignSample {
        t,
        u_h,
        f,
        v: [gain * u_h[0], gain * u_h[1], 2.0 * gain * u_h[2]],
    }
}

/// Runs the whole check at 100 Hz; the report.
fn run(w: Wiring) -> PreflightReport {
    let map = WrenchMap::default();
    let mut check = SignCheck::new(SignCheckConfig::default(), map);
    for k in 0..4000 {
        let t = f64::from(k) * 0.01;
        if let SignProgress::Done(report) = check.step(&sample(t, w, &map)) {
            return report;
        }
    }
    panic!("the sign check never finished");
}

fn status(report: &PreflightReport, name: &str) -> CheckStatus {
    report.check(name).expect(name).status
}

#[test]
fn a_cup_wired_right_passes_every_check() {
    let report = run(Wiring::default());
    assert!(report.ok, "{report:#?}");
    let names: Vec<&str> = report.checks.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, SIGN_CHECK_NAMES);
    let push = report.check("sign_push_forward").expect("push");
    assert!(push.value.starts_with("f_x +15.0 N"), "{}", push.value);
}

#[test]
fn a_mirrored_f_x_is_named_with_its_causes() {
    let report = run(Wiring {
        mirror_fx: true,
        ..Wiring::default()
    });
    assert_eq!(report.first_failed.as_deref(), Some("sign_push_forward"));
    let push = report.check("sign_push_forward").expect("push");
    assert!(push.hint.starts_with("f_x reads mirrored"), "{}", push.hint);
    assert!(push.hint.contains("mounting"), "{}", push.hint);
    assert_eq!(status(&report, "sign_chambers"), CheckStatus::Pass);
    assert_eq!(status(&report, "sign_twist_clockwise"), CheckStatus::Pass);
}

#[test]
fn a_swap_across_the_cup_names_both_chambers() {
    for (a, b) in [(0, 1), (0, 2), (1, 3), (2, 3)] {
        let report = run(Wiring {
            swap: Some((a, b)),
            ..Wiring::default()
        });
        assert_eq!(
            report.first_failed.as_deref(),
            Some("sign_chambers"),
            "{a},{b}"
        );
        let check = report.check("sign_chambers").expect("chambers");
        let pair = format!("P{} and P{}", a + 1, b + 1);
        assert_eq!(
            check.value,
            format!("{pair} respond as each other: swapped")
        );
        assert!(check.hint.contains("serial line"), "{}", check.hint);
    }
}

#[test]
fn a_swap_within_one_side_is_invisible_to_a_yaw_moment() {
    // P1 ↔ P4 and P2 ↔ P3 share a side: the pre-flight's bias check, not
    // this one, can see them (docs/hardware.md).
    for pair in [(0, 3), (1, 2)] {
        let report = run(Wiring {
            swap: Some(pair),
            ..Wiring::default()
        });
        assert!(report.ok, "{pair:?}: {report:#?}");
    }
}

#[test]
fn a_dead_chamber_is_named() {
    for i in 0..4 {
        let report = run(Wiring {
            dead: Some(i),
            ..Wiring::default()
        });
        assert_eq!(report.first_failed.as_deref(), Some("sign_chambers"));
        let check = report.check("sign_chambers").expect("chambers");
        assert_eq!(
            check.value,
            format!("P{} did not respond in any step", i + 1)
        );
        assert!(check.hint.contains("tube"), "{}", check.hint);
    }
}

#[test]
fn a_controller_against_the_force_fails_each_step() {
    let report = run(Wiring {
        backwards_controller: true,
        ..Wiring::default()
    });
    assert_eq!(status(&report, "sign_chambers"), CheckStatus::Pass);
    for name in [
        "sign_push_forward",
        "sign_pull_left",
        "sign_twist_clockwise",
    ] {
        let check = report.check(name).expect(name);
        assert_eq!(check.status, CheckStatus::Fail, "{name}");
        assert!(check.hint.contains("would-be"), "{name}: {}", check.hint);
    }
}

#[test]
fn a_step_nobody_answers_ends_at_its_timeout_and_fails() {
    let map = WrenchMap::default();
    let config = SignCheckConfig::default();
    let mut check = SignCheck::new(config, map);
    let mut last = None;
    for k in 0..10_000 {
        let t = f64::from(k) * 0.01;
        let s = SignSample {
            t,
            ..SignSample::default()
        };
        if let SignProgress::Done(report) = check.step(&s) {
            last = Some((t, report));
            break;
        }
    }
    let (t, report) = last.expect("finished");
    let expected = config.rest_s + 3.0 * config.step_timeout_s;
    assert!(
        (t - expected).abs() < 0.05,
        "ended at {t} s, not {expected}"
    );
    assert_eq!(report.first_failed.as_deref(), Some("sign_chambers"));
    let push = report.check("sign_push_forward").expect("push");
    assert!(push.value.starts_with("no push seen"), "{}", push.value);
}

#[test]
fn the_last_steps_force_does_not_count_for_the_next() {
    // The person keeps pushing after the push step ends: the left step
    // waits until the chambers settle, so the push is not read as it.
    let map = WrenchMap::default();
    let mut check = SignCheck::new(SignCheckConfig::default(), map);
    let mut step = SignStep::Rest;
    for k in 0..1200 {
        let t = f64::from(k) * 0.01;
        let pull = if t < 2.5 { 0.0 } else { 15.0 };
        let f = cup::chamber_forces(pull, 0.0, 0.0);
        let s = SignSample {
            t,
            u_h: map.apply(&f),
            f,
            v: [0.3, 0.0, 0.0],
        };
        match check.step(&s) {
            SignProgress::Step {
                step: now, held_s, ..
            } => {
                if now == SignStep::PullLeft {
                    assert!(
                        held_s == 0.0,
                        "the held push counted for the pull: {held_s}"
                    );
                }
                step = now;
            }
            SignProgress::Done(r) => panic!("finished early: {r:#?}"),
        }
    }
    assert_eq!(step, SignStep::PullLeft);
}
