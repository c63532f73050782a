//! Tests of the world: the sign properties (i)–(iii) of DESIGN §7, the
//! barrier raising the weakest chamber, detachment, the held sensor, and
//! bit-for-bit resumption.

use super::*;
use crate::admittance::{Controller, ControllerInput};
use crate::barrier;
use crate::params::Params;
use crate::sim::cup::CHAMBER_SPACING_M;
use crate::sim::scenario::ScenarioKind;

const DT: f64 = 0.002;

fn min4(f: &[f64; 4]) -> f64 {
    f.iter().copied().fold(f64::INFINITY, f64::min)
}

/// An operator's world with a sensor that samples every tick.
fn external() -> SimWorld {
    let scenario = Scenario {
        sensor_hz: 500.0,
        ..Scenario::default()
    };
    SimWorld::new(scenario, PersonMode::External).expect("valid")
}

/// The arc's person before the hand starts to move (t < start_delay_s):
/// the hand holds still on the end's start position.
fn still_hand(sensor_hz: f64) -> SimWorld {
    let scenario = Scenario {
        sensor_hz,
        ..Scenario::new(ScenarioKind::Arc)
    };
    SimWorld::new(scenario, PersonMode::Scripted).expect("valid")
}

fn yawed(theta: f64) -> RobotState {
    RobotState {
        pose_world: [0.0, 0.0, theta],
        velocity_body: [0.0; 3],
    }
}

#[test]
fn starts_at_rest_with_a_first_sample() {
    let w = still_hand(10.0);
    let s = w.observe();
    assert_eq!(s.time_s, 0.0);
    assert!(s.new_sample && !s.detached && s.detached_at_s.is_none());
    // At rest the chambers carry only the weight's pitch couple, which u_h
    // does not see.
    let d = w.scenario().cup_pitch_moment_nm / (2.0 * 0.025);
    for (f, q) in s.true_f_n.iter().zip([d, d, -d, -d]) {
        assert!((f - q).abs() < 1e-12, "{:?}", s.true_f_n);
    }
    assert!(s.u_h.iter().all(|u| u.abs() < 1e-12), "{:?}", s.u_h);
    assert_eq!(s.hand_m, s.object_end_m);
    let r = w.scenario().end_radius_m();
    assert!((s.object_end_m[0] - r).abs() < 1e-15);
}

#[test]
fn property_i_pulling_the_object_away_puts_every_chamber_in_tension() {
    // An operator pulling along body x …
    let mut w = external();
    w.set_hand_input(Some(HandInput {
        fx_n: 20.0,
        ..HandInput::default()
    }));
    let s = w.step([0.0; 3], DT);
    assert!(s.true_f_n.iter().all(|f| *f < 0.0), "{:?}", s.true_f_n);
    assert!((s.u_h[0] - 20.0).abs() < 1e-12, "u_h reads the pull back");
    // … and the scripted person pulling ahead of a robot that stays put.
    let mut w = SimWorld::new(Scenario::default(), PersonMode::Scripted).expect("valid");
    let mut s = w.observe();
    for _ in 0..1000 {
        s = w.step([0.0; 3], DT);
    }
    assert!(s.person_force_body_n[0] > 0.0);
    assert!(s.true_f_n.iter().all(|f| *f < 0.0), "{:?}", s.true_f_n);
}

#[test]
fn property_ii_a_yaw_moment_adds_plus_tau_over_2b_left_minus_right() {
    let mut w = external();
    let base = w.step([0.0; 3], DT).true_f_n;
    let tau = 0.9;
    w.set_hand_input(Some(HandInput {
        tau_nm: tau,
        ..HandInput::default()
    }));
    let f = w.step([0.0; 3], DT).true_f_n;
    let d = tau / (2.0 * CHAMBER_SPACING_M);
    for (i, expect) in [d, -d, -d, d].iter().enumerate() {
        assert!(
            (f[i] - base[i] - expect).abs() < 1e-12,
            "chamber {i}: {f:?}"
        );
    }
    // A lateral force at the end is a moment lever · F_y about the cup.
    w.set_hand_input(Some(HandInput {
        fy_n: 2.0,
        ..HandInput::default()
    }));
    let s = w.step([0.0; 3], DT);
    assert!((s.person_tau_cup_nm - 2.0 * w.scenario().lever_m).abs() < 1e-12);
}

#[test]
fn property_iii_turning_the_robot_moves_f_along_minus_plus_plus_minus() {
    let sign = [-1.0, 1.0, 1.0, -1.0];
    for dtheta in [0.01, -0.01, 0.1] {
        let mut w = still_hand(10.0);
        let before = w.observe().true_f_n;
        w.set_robot(yawed(dtheta));
        let after = w.observe().true_f_n;
        for i in 0..4 {
            let change = after[i] - before[i];
            assert!(
                change * sign[i] * dtheta > 0.0,
                "Δθ {dtheta}: chamber {i} moved {change}"
            );
        }
    }
}

/// A robot turned right of a still hand: the hand pulls the end left, the
/// right chambers P2, P3 are near the barrier.
fn near_barrier(sensor_hz: f64) -> SimWorld {
    let mut w = still_hand(sensor_hz);
    w.set_robot(yawed(-0.2));
    w
}

#[test]
fn the_barrier_torque_turns_the_robot_the_way_that_raises_min_f() {
    let p = Params::default();
    let w = near_barrier(500.0);
    let f = w.observe().true_f_n;
    let bar = barrier::evaluate(&f, &p);
    assert!(bar.f_m < p.f0, "the barrier acts: f_m {}", bar.f_m);
    assert!(bar.torque_nm > 0.0);
    // A small turn in the direction of F_v raises the weakest chamber.
    let mut turned = w.clone();
    turned.set_robot(yawed(-0.2 + 0.01 * bar.torque_nm.signum()));
    assert!(min4(&turned.observe().true_f_n) > min4(&f));
}

#[test]
fn with_the_barrier_on_min_f_rises_above_the_barrier_off_run() {
    let run = |bap: bool| {
        let mut w = near_barrier(500.0);
        let mut c = Controller::new(Params {
            bap,
            ..Params::default()
        })
        .expect("valid");
        let mut s = w.observe();
        let mut mins = Vec::new();
        for _ in 0..150 {
            let out = c.step(&ControllerInput {
                u_h: s.u_h,
                f: s.f_n,
                dt_s: DT,
            });
            s = w.step(out.v, DT);
            mins.push(min4(&s.true_f_n));
        }
        mins
    };
    let (on, off) = (run(true), run(false));
    for k in 0..on.len() {
        assert!(
            on[k] >= off[k] - 1e-9,
            "tick {k}: on {} off {}",
            on[k],
            off[k]
        );
    }
    // 0.3 s later the barrier has bought a clear margin.
    assert!(on[149] > off[149] + 1.0, "on {} off {}", on[149], off[149]);
}

#[test]
fn detachment_latches_and_unloads_the_cup() {
    let mut w = external();
    w.step([0.0; 3], DT);
    w.set_hand_input(Some(HandInput {
        fx_n: 250.0, // −62.5 N per chamber
        ..HandInput::default()
    }));
    let s = w.step([0.0; 3], DT);
    assert!(s.detached);
    let t = s.detached_at_s.expect("recorded");
    assert!((t - 2.0 * DT).abs() < 1e-15);
    assert!(
        min4(&s.true_f_n) < -48.0,
        "the breaking tick shows the load"
    );
    w.set_hand_input(None);
    for _ in 0..100 {
        let s = w.step([0.0; 3], DT);
        assert!(s.detached && s.detached_at_s == Some(t), "stays dropped");
        assert_eq!(s.true_f_n, [0.0; 4]);
        assert_eq!(s.person_force_body_n, [0.0; 2]);
    }
    w.reset();
    assert!(!w.observe().detached, "reset picks the object up again");
    assert!(
        w.hand_input().is_none(),
        "the cleared input stays cleared over reset"
    );
}

#[test]
fn the_sensor_holds_between_samples() {
    let mut w = SimWorld::new(Scenario::default(), PersonMode::Scripted).expect("valid");
    let mut held = w.observe().f_n;
    let mut fresh = 0;
    for k in 1..=1000 {
        let s = w.step([0.0; 3], DT);
        if s.new_sample {
            fresh += 1;
            assert_eq!(k % 50, 0, "10 Hz on a 2 ms grid: every 50th tick");
            assert_eq!(s.f_n, s.true_f_n);
            held = s.f_n;
        } else {
            assert_eq!(s.f_n, held);
        }
        assert_eq!(s.u_h, WrenchMap::default().apply(&s.f_n));
    }
    assert_eq!(fresh, 20);
}

#[test]
fn bad_dt_and_bad_input_change_nothing() {
    let mut w = external();
    let before = w.observe();
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let s = w.step([1.0, 0.0, 1.0], dt);
        assert_eq!(s.time_s, before.time_s);
        assert_eq!(s.robot_pose, before.robot_pose);
        assert!(!s.new_sample);
    }
    w.set_hand_input(Some(HandInput {
        fx_n: f64::NAN,
        ..HandInput::default()
    }));
    assert!(w.hand_input().is_none());
    let s = w.step([f64::NAN; 3], DT);
    assert!(s.robot_velocity.iter().all(|v| *v == 0.0));
}

#[test]
fn a_saved_world_resumes_bit_for_bit() {
    let mut w =
        SimWorld::new(Scenario::new(ScenarioKind::Arc), PersonMode::Scripted).expect("valid");
    for k in 0..2600u32 {
        w.step([0.0, 0.0, 0.3 * f64::from(k % 7)], DT);
    }
    let saved = serde_json::to_string(&w).expect("serialise");
    let mut resumed: SimWorld = serde_json::from_str(&saved).expect("deserialise");
    assert_eq!(resumed, w);
    for k in 0..500u32 {
        let cmd = [0.1, 0.0, 0.01 * f64::from(k)];
        let (a, b) = (w.step(cmd, DT), resumed.step(cmd, DT));
        assert_eq!(a, b);
        assert_eq!(a.time_s.to_bits(), b.time_s.to_bits());
    }
}

#[test]
fn switching_person_modes() {
    let mut w = SimWorld::new(Scenario::default(), PersonMode::Scripted).expect("valid");
    assert_eq!(w.person(), PersonMode::Scripted);
    w.set_person(PersonMode::External);
    w.set_hand_input(Some(HandInput {
        fx_n: 4.0,
        fy_n: 0.0,
        tau_nm: 0.0,
    }));
    let s = w.step([0.0; 3], DT);
    assert_eq!(s.person_force_body_n, [4.0, 0.0]);
    assert_eq!(
        s.hand_m, s.object_end_m,
        "the operator's hand is on the end"
    );
    w.set_hand_input(None);
    assert_eq!(w.step([0.0; 3], DT).person_force_body_n, [0.0, 0.0]);
    let bad = Scenario {
        sensor_hz: 0.0,
        ..Scenario::default()
    };
    assert_eq!(
        SimWorld::new(bad, PersonMode::Scripted).map_err(|e| e.field),
        Err("sensor_hz")
    );
}

/// A held script keeps the person's hand on its first pose however long
/// the world runs; started, it plays from its beginning (the same hand
/// path, shifted to the start), and a reset runs it from zero again.
#[test]
fn a_held_script_waits_for_its_start() {
    let mut w = still_hand(500.0);
    let first = w.observe().hand_m;
    w.hold_script();
    assert_eq!(w.script_time_s(), None);
    let delay = w.scenario().start_delay_s;
    let move_ticks = ((delay + w.scenario().move_time_s) / DT) as usize;
    for _ in 0..move_ticks {
        w.step([0.0; 3], DT);
    }
    let s = w.observe();
    assert_eq!(s.hand_m, first, "held: the person did not move");
    assert!(!s.detached);

    w.start_script();
    let started_at = w.observe().time_s;
    let mut fresh = still_hand(500.0);
    for _ in 0..((delay + 1.0) / DT) as usize {
        w.step([0.0; 3], DT);
        fresh.step([0.0; 3], DT);
    }
    let (a, b) = (w.observe().hand_m, fresh.observe().hand_m);
    assert_ne!(a, first, "started: the person moves");
    // Same script time: the same hand position (up to the rounding of
    // the shifted clock).
    assert!(
        (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9,
        "{a:?} {b:?}"
    );
    let t = w.script_time_s().expect("running");
    assert!((t - (w.observe().time_s - started_at)).abs() < 1e-12);

    w.reset();
    assert_eq!(
        w.script_time_s(),
        Some(0.0),
        "a reset runs the script from zero"
    );
}

/// A world saved before scripts could be held loads with its script
/// running from zero.
#[test]
fn a_saved_world_without_a_script_clock_loads_running() {
    let w = still_hand(10.0);
    let mut v = serde_json::to_value(&w).expect("serialise");
    v.as_object_mut().expect("object").remove("script_origin_s");
    let back: SimWorld = serde_json::from_value(v).expect("load");
    assert_eq!(back.script_time_s(), Some(0.0));
}
