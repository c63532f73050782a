//! The controller with `bap_mode`: the barrier sees f̂ in
//! `predictive`, f in `paper`, f_m stays the held sample's, and the mode
//! switches live at a tick boundary without touching the state.

use super::*;
use crate::barrier::predictive::HEADING_DIRECTION;

const DT: f64 = 0.002;

/// Chambers near the boundary, right side (P2, P3) lowest: the paper's
/// barrier turns +θ.
fn near_boundary(x: f64) -> [f64; 4] {
    std::array::from_fn(|i| -30.0 + HEADING_DIRECTION[i] * x)
}

fn input(f: [f64; 4]) -> ControllerInput {
    ControllerInput {
        u_h: [0.0, 0.0, 0.5],
        f,
        dt_s: DT,
    }
}

#[test]
fn predictive_mode_evaluates_the_barrier_on_f_hat() {
    let p = Params {
        bap_mode: BapMode::Predictive,
        ..Params::default()
    };
    let mut c = Controller::new(p).expect("valid");
    let mut last = TickOutput::default();
    for k in 0..100 {
        // A new sample every 50 ticks (10 Hz).
        let f = near_boundary(-5.0 - f64::from(k / 50));
        last = c.step(&input(f));
        let want = barrier::evaluate(&last.f_hat, &p);
        assert_eq!(last.f_v.to_bits(), want.torque_nm.to_bits(), "tick {k}");
        assert_eq!(last.w.to_bits(), want.w.to_bits());
        assert_eq!(last.f_hat_m.to_bits(), want.f_m.to_bits());
        // The logged f_m and the violation flag are the held sample's.
        let held = barrier::evaluate(&f, &p);
        assert_eq!(last.f_m.to_bits(), held.f_m.to_bits());
        assert_eq!(last.barrier_violated, held.violated);
    }
    // The robot turned +θ (the person's moment and the barrier): f̂ leads
    // f along d, so the predicted margin differs from the held one.
    assert!(last.pose[2] > 0.0);
    assert!((last.f_hat_m - last.f_m).abs() > 0.1, "{last:?}");
}

#[test]
fn paper_mode_logs_f_hat_but_uses_f() {
    let p = Params::default();
    let mut c = Controller::new(p).expect("valid");
    for k in 0..60 {
        let f = near_boundary(-5.0 - f64::from(k / 50));
        let out = c.step(&input(f));
        let paper = barrier::evaluate(&f, &p);
        assert_eq!(out.f_v.to_bits(), paper.torque_nm.to_bits());
        let hat_m = barrier::smooth_min(&out.f_hat).0 - p.f_min;
        assert_eq!(out.f_hat_m.to_bits(), hat_m.to_bits());
    }
}

#[test]
fn the_mode_switches_live_keeping_state_and_predictor() {
    let paper = Params::default();
    let predictive = Params {
        bap_mode: BapMode::Predictive,
        ..paper
    };
    let mut c = Controller::new(paper).expect("valid");
    for k in 0..75 {
        c.step(&input(near_boundary(-5.0 - f64::from(k / 50))));
    }
    let (state, predictor) = (*c.state(), *c.predictor());
    assert!(predictor.have_sample && predictor.omega_lag > 0.0);
    c.set_params(predictive).expect("valid");
    assert_eq!(*c.state(), state, "a switch resets nothing");
    assert_eq!(*c.predictor(), predictor);
    // The next tick is predictive, from the warm predictor: it equals a
    // predictor stepped by hand from the saved state.
    let f = near_boundary(-6.0);
    let out = c.step(&input(f));
    let mut by_hand = predictor;
    let pred = by_hand.step(
        &crate::barrier::predictive::PredictorInput {
            f,
            theta_k: state.pose[2],
            v_z: state.v[2],
        },
        &predictor_gains(&predictive),
    );
    assert_eq!(out.f_hat, pred.f_hat);
    let want = barrier::evaluate(&pred.f_hat, &predictive).torque_nm;
    assert_eq!(out.f_v.to_bits(), want.to_bits());
    assert_ne!(
        out.f_v.to_bits(),
        barrier::evaluate(&f, &predictive).torque_nm.to_bits(),
        "f̂ ≠ f here, so the switch is visible"
    );
    // And back: the paper's torque on the held f again.
    c.set_params(paper).expect("valid");
    let out = c.step(&input(f));
    assert_eq!(
        out.f_v.to_bits(),
        barrier::evaluate(&f, &paper).torque_nm.to_bits()
    );
    // reset() clears the predictor.
    c.reset();
    assert_eq!(
        *c.predictor(),
        crate::barrier::predictive::BapPredictor::default()
    );
}

#[test]
fn the_patch_takes_the_mode_and_refuses_null_by_name() {
    let p = Params::default()
        .patched_from_json(r#"{"bap_mode": "predictive", "s_hat": 800, "tau_hat": 0.12}"#)
        .expect("valid");
    assert_eq!(p.bap_mode, BapMode::Predictive);
    assert!((p.s_hat - 800.0).abs() < f64::EPSILON);
    let e = Params::default()
        .patched_from_json(r#"{"bap_mode": null}"#)
        .expect_err("null");
    assert!(e.to_string().contains("bap_mode"), "{e}");
    let e = Params::default()
        .patched_from_json(r#"{"tau_hat": 0.001}"#)
        .expect_err("below one tick");
    assert!(e.to_string().contains("tau_hat"), "{e}");
}

/// `adaptive`: the paper's law bit for bit until the online estimate has
/// converged, then the barrier on f̂ with the estimate's safe-side gains.
/// The chambers follow the estimator's own model (ŝ 200 N/rad, b̂ 20
/// N·s/rad, 10 Hz) of the controller's own lag model, and the person's
/// moment wobbles the heading to excite it.
#[test]
fn adaptive_is_the_paper_law_until_the_online_estimate_converges() {
    let adaptive = Params {
        bap_mode: BapMode::Adaptive,
        ..Params::default()
    };
    let mut c = Controller::new(adaptive).expect("valid");
    let mut twin = Controller::new(Params::default()).expect("valid");
    let mut f = near_boundary(0.0);
    let (mut paper_ticks, mut adaptive_ticks) = (0, 0);
    for k in 0..10_000u32 {
        let t = f64::from(k) * DT;
        if k % 50 == 0 {
            let q = c.predictor();
            f = near_boundary(200.0 * q.theta_lag + 20.0 * q.omega_lag);
        }
        let i = ControllerInput {
            u_h: [0.0, 0.0, (2.1 * t).sin() + 0.5 * (5.3 * t).cos()],
            f,
            dt_s: DT,
        };
        let online = c.rls().gains(adaptive.tau_hat);
        let out = c.step(&i);
        match online {
            None => {
                let want = twin.step(&i);
                assert_eq!(out.v, want.v, "tick {k}: not the paper's law");
                assert_eq!(out.f_v.to_bits(), want.f_v.to_bits());
                paper_ticks += 1;
            }
            Some(g) => {
                assert!(g.s_hat <= c.rls().estimate[0] && g.b_hat >= c.rls().estimate[1]);
                let hat = barrier::evaluate(&out.f_hat, &adaptive);
                assert_eq!(out.f_v.to_bits(), hat.torque_nm.to_bits(), "tick {k}");
                adaptive_ticks += 1;
            }
        }
    }
    let [s, b] = c.rls().estimate;
    assert!(
        (s - 200.0).abs() < 10.0 && (b - 20.0).abs() < 2.0,
        "{:?}",
        c.rls()
    );
    assert!(
        paper_ticks > 0 && adaptive_ticks > 5_000,
        "{paper_ticks} / {adaptive_ticks}"
    );
    // A reset forgets the estimate: the paper's law again.
    c.reset();
    assert_eq!(c.rls().gains(adaptive.tau_hat), None);
}
