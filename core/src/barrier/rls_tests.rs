use super::*;
use crate::barrier::predictive::{BapPredictor, PredictorGains};

/// A world of the estimator's own model: a robot lagging its command by
/// `tau`, a person turning steadily, chamber heading component
/// δ = s·(θ_ℓ − θ_h) + b·(ω_ℓ − ω_h) (+ a deterministic wobble), sampled at
/// 10 Hz. Returns the estimator after `seconds`, and a copy after each
/// sample's update count.
fn world(s: f64, b: f64, wobble_n: f64, seconds: f64, turning: bool) -> BapRls {
    let tau = 0.1;
    let g = PredictorGains {
        s_hat: 1.0,
        b_hat: 0.0,
        tau_hat: tau,
    };
    let mut robot = BapPredictor::default();
    let mut rls = BapRls::default();
    let ticks = (seconds / 0.002) as u32;
    for k in 0..ticks {
        let t = f64::from(k) * 0.002;
        let omega_h = 0.3;
        let theta_h = omega_h * t;
        if k % 50 == 0 {
            let wobble = wobble_n * (f64::from(k) * 1.7).sin();
            let delta = s * (robot.theta_lag - theta_h) + b * (robot.omega_lag - omega_h) + wobble;
            rls.sample(delta, robot.theta_lag, robot.omega_lag);
        }
        let omega_cmd = if turning {
            0.3 + 0.6 * (2.1 * t).sin() + 0.3 * (5.3 * t).cos()
        } else {
            0.0
        };
        robot.follow_command(omega_cmd, 0.002, &g);
    }
    rls
}

#[test]
fn converges_on_its_own_model_and_hands_over_safe_side_gains() {
    let rls = world(800.0, 60.0, 0.0, 12.0, true);
    let [s, b] = rls.estimate;
    assert!((s - 800.0).abs() < 8.0, "{rls:?}");
    assert!((b - 60.0).abs() < 3.0, "{rls:?}");
    let g = rls.gains(0.12).expect("converged");
    assert!(g.s_hat <= s && g.b_hat >= b, "{g:?} from {rls:?}");
    assert_eq!(g.tau_hat, 0.12);
}

#[test]
fn with_sensor_wobble_the_safe_side_brackets_the_truth() {
    let rls = world(800.0, 60.0, 1.5, 20.0, true);
    let g = rls.gains(0.1).expect("converged");
    assert!(g.s_hat < 800.0, "ŝ low: {g:?} from {rls:?}");
    assert!(g.b_hat > 60.0, "b̂ high: {g:?} from {rls:?}");
    assert!(g.s_hat > 400.0, "still an estimate: {g:?}");
}

#[test]
fn nothing_is_handed_over_before_it_has_converged() {
    let early = world(800.0, 60.0, 0.0, 1.0, true);
    assert!(early.updates < MIN_UPDATES, "{early:?}");
    assert_eq!(early.gains(0.1), None);
    assert_eq!(BapRls::default().gains(0.1), None);
}

#[test]
fn a_robot_standing_still_never_converges_and_nothing_winds_up() {
    let still = world(800.0, 60.0, 0.5, 30.0, false);
    assert_eq!(still.updates, 0, "no excitation, no update: {still:?}");
    assert_eq!(still.gains(0.1), None);
    assert!(
        still
            .p
            .iter()
            .flatten()
            .all(|v| v.is_finite() && v.abs() <= 1e8)
    );
}

#[test]
fn a_non_finite_sample_changes_nothing() {
    let rls = world(800.0, 60.0, 0.0, 12.0, true);
    for bad in [
        (f64::NAN, 0.0, 0.0),
        (0.0, f64::INFINITY, 0.0),
        (0.0, 0.0, f64::NEG_INFINITY),
    ] {
        let mut r = rls;
        r.sample(bad.0, bad.1, bad.2);
        assert_eq!(r, rls);
    }
}

#[test]
fn an_estimate_outside_the_envelope_is_not_used() {
    // A cup whose chambers fall with heading (ŝ < 0): the regression finds
    // it, and the barrier is not handed a gain it would divide by.
    let rls = world(-500.0, 60.0, 0.0, 12.0, true);
    assert!(rls.estimate[0] < 0.0, "{rls:?}");
    assert_eq!(rls.gains(0.1), None);
}

#[test]
fn its_envelopes_are_the_parameters_own() {
    for (name, (lo, hi)) in [("s_hat", S_RANGE), ("b_hat", B_RANGE)] {
        let row = crate::params::numeric_param(name).expect(name);
        assert_eq!(
            (row.min.to_bits(), row.max.to_bits()),
            (lo.to_bits(), hi.to_bits()),
            "{name}"
        );
    }
}
