//! The predictive barrier's predictor on hand-computed cases, and on a linear world
//! where its model is exact.

use super::*;

const DT: f64 = 0.002;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn gains(tau_hat: f64) -> PredictorGains {
    PredictorGains {
        s_hat: 1000.0,
        b_hat: 100.0,
        tau_hat,
    }
}

fn shifted(f: [f64; 4], x: f64) -> [f64; 4] {
    std::array::from_fn(|i| f[i] + HEADING_DIRECTION[i] * x)
}

#[test]
fn heading_component_by_hand() {
    assert_eq!(heading_component(&[-10.0; 4]), 0.0);
    // ¼(−1·1 + 1·2 + 1·3 − 1·4) = 0.
    assert_eq!(heading_component(&[1.0, 2.0, 3.0, 4.0]), 0.0);
    assert!(close(
        heading_component(&shifted([-7.0; 4], 30.0)),
        30.0,
        1e-15
    ));
}

#[test]
fn lag_model_by_hand() {
    let g = gains(0.1);
    let mut p = BapPredictor::default();
    p.follow_command(1.0, DT, &g);
    // ω_ℓ = 0 + (1 − 0)·0.02, θ_ℓ = 0.02·0.002.
    assert!(close(p.omega_lag, 0.02, 1e-15));
    assert!(close(p.theta_lag, 4e-5, 1e-15));
    p.follow_command(1.0, DT, &g);
    // ω_ℓ = 0.02 + 0.98·0.02 = 0.0396, θ_ℓ = 4e-5 + 0.0396·0.002.
    assert!(close(p.omega_lag, 0.0396, 1e-15));
    assert!(close(p.theta_lag, 1.192e-4, 1e-14));
    assert!(close(p.since_sample_s, 0.004, 1e-15));
    // A late tick of 0.5 s > τ̂: the gain is capped at 1, no overshoot.
    p.follow_command(-2.0, 0.5, &g);
    assert_eq!(p.omega_lag, -2.0);
}

#[test]
fn first_sample_has_no_estimate_and_predicts_from_the_command_lead() {
    let g = gains(0.1);
    let mut p = BapPredictor::default();
    let f = [-10.0, -12.0, -11.0, -9.0];
    // θ_k = 0.01, v_z = 0.2, lag model at rest: Δe = 0.01 − 0 − 0,
    // Δω = 0.2, shift = 1000·0.01 + 100·0.2 = 30.
    let out = p.step(
        &PredictorInput {
            f,
            theta_k: 0.01,
            v_z: 0.2,
        },
        &g,
    );
    assert!(out.new_sample);
    assert_eq!(p.omega_person, 0.0);
    for i in 0..4 {
        assert!(close(out.f_hat[i], shifted(f, 30.0)[i], 1e-14), "{out:?}");
    }
}

#[test]
fn estimate_and_prediction_by_hand() {
    // τ̂ = one tick: the lag model follows each command exactly.
    let g = gains(DT);
    let mut p = BapPredictor::default();
    let f1 = [-10.0; 4];
    let rest = PredictorInput {
        f: f1,
        ..PredictorInput::default()
    };
    assert!(p.step(&rest, &g).new_sample);
    for _ in 0..50 {
        p.follow_command(0.5, DT, &g);
        // Held sample: not new.
        assert!(!p.step(&rest, &g).new_sample);
    }
    // T_j = 0.1 s, Δθ_ℓ = 0.05, Δω_ℓ = 0.5, Δδ = 30:
    // ω̂_h = 0.05/0.1 + (100·0.5 − 30)/(1000·0.1) = 0.7.
    let f2 = shifted(f1, 30.0);
    let at = PredictorInput {
        f: f2,
        theta_k: 0.08,
        v_z: 0.6,
    };
    let out = p.step(&at, &g);
    assert!(out.new_sample);
    assert!(close(p.omega_person, 0.7, 1e-12), "{}", p.omega_person);
    // Δe = 0.08 − 0.05 − 0.7·(0 + 0.002) = 0.0286, Δω = 0.1:
    // shift = 28.6 + 10 = 38.6.
    for i in 0..4 {
        assert!(close(out.f_hat[i], shifted(f2, 38.6)[i], 1e-11), "{out:?}");
    }
    // One tick on, same sample: the horizon grows by dt, the person's
    // predicted motion by ω̂_h·dt: shift = 38.6 − 1000·0.7·0.002 = 37.2.
    p.follow_command(0.6, DT, &g);
    let out = p.step(&at, &g);
    assert!(!out.new_sample);
    for i in 0..4 {
        assert!(close(out.f_hat[i], shifted(f2, 37.2)[i], 1e-11), "{out:?}");
    }
}

/// A world whose chambers follow the predictor's own model exactly,
/// δ = ŝ(θ_r − θ_h) + b̂(ω_r − ω_h), with a robot lagging as the model does
/// and a person turning at a constant rate: from the second sample on the
/// estimate is the person's true rate, whatever the commands.
#[test]
fn the_estimate_is_exact_in_a_world_of_its_own_model() {
    let g = gains(0.1);
    let (s_true, b_true, omega_h) = (g.s_hat, g.b_hat, 0.35);
    let mut robot = BapPredictor::default(); // only its lag model is used
    let mut p = BapPredictor::default();
    let base = [-15.0, -14.0, -16.0, -15.5];
    let mut held = base;
    let mut checked = 0;
    for k in 0..2000u32 {
        let t = f64::from(k) * DT;
        if k % 50 == 0 {
            let delta =
                s_true * (robot.theta_lag - omega_h * t) + b_true * (robot.omega_lag - omega_h);
            held = shifted(base, delta);
        }
        let v_z = 0.8 * (3.0 * t).sin();
        let out = p.step(
            &PredictorInput {
                f: held,
                theta_k: 0.0,
                v_z,
            },
            &g,
        );
        if out.new_sample && k >= 100 {
            assert!(
                close(p.omega_person, omega_h, 1e-9),
                "k {k}: {}",
                p.omega_person
            );
            checked += 1;
        }
        let v_next = 0.8 * (3.0 * (t + DT)).sin();
        p.follow_command(v_next, DT, &g);
        robot.follow_command(v_next, DT, &g);
    }
    assert_eq!(checked, 38);
}

#[test]
fn an_identical_sample_is_held_not_taken() {
    let g = gains(0.1);
    let mut p = BapPredictor::default();
    let input = PredictorInput {
        f: [-3.0; 4],
        ..PredictorInput::default()
    };
    assert!(p.step(&input, &g).new_sample);
    p.follow_command(0.1, DT, &g);
    assert!(!p.step(&input, &g).new_sample);
    assert!(close(p.since_sample_s, DT, 1e-15));
}
