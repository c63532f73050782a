//! Calibration of the predictive BAP's ŝ, b̂, τ̂ from a recorded run
//! (`tandem calibrate bap`). The predictor's model says the
//! heading part of the chambers, δ = ¼·d·f, moves with the robot's lagged
//! heading and yaw rate against the person's, up to a constant:
//! δ = ŝ(θ_ℓ − θ_h) + b̂(ω_ℓ − ω_h). Second differences over consecutive samples cancel a person
//! turning at a steady rate, leaving the regression of the issue,
//!
//!   Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ,
//!
//! solved by least squares for each τ̂ on a grid; the τ̂ with the smallest
//! residual wins. θ_ℓ, ω_ℓ are rebuilt from the logged command (the
//! `omega_z` column is v_{k+1}) with the same lag model the controller runs
//! ([`crate::barrier_predictive::BapPredictor::follow_command`]); a new
//! sample is a tick whose forces differ from the last, as in the controller.

use thiserror::Error;

use crate::barrier_predictive::{BapPredictor, PredictorGains, heading_component};

/// One tick of a recorded run, as the fit needs it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BapTick {
    /// The dt (s) the tick integrated over; after a gap, the time since
    /// the last tick kept.
    pub dt_s: f64,
    /// Rows are missing before this one (a recorder that dropped records
    /// on a starved machine): the lag model is carried over the gap on
    /// `dt_s` with the last command, and no second difference is taken
    /// until it has settled again ([`SETTLE_TAUS`] τ̂ later).
    pub gap: bool,
    /// The command's yaw rate v_{k+1,z} (rad/s).
    pub omega_cmd: f64,
    /// The held chamber forces (N).
    pub f: [f64; 4],
}

/// The fitted constants and how well they explain the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BapFit {
    /// ŝ (N/rad).
    pub s_hat: f64,
    /// b̂ (N·s/rad).
    pub b_hat: f64,
    /// τ̂ (s).
    pub tau_hat: f64,
    /// Samples used (second differences: samples − 2).
    pub samples: usize,
    /// R² of the regression at the chosen τ̂.
    pub r_squared: f64,
}

/// Why no fit could be made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum BapFitError {
    /// Fewer than 8 distinct samples.
    #[error("only {samples} distinct sensor samples: the fit needs at least 8")]
    TooFewSamples {
        /// Distinct samples found.
        samples: usize,
    },
    /// The robot hardly turned: ŝ and b̂ are not identifiable.
    #[error("the robot did not turn enough to fit ŝ and b̂ (Σ(Δ²θ_ℓ)² too small)")]
    NotExcited,
}

/// After a gap, samples are left out of the regression for this many τ̂:
/// the lag model's ω_ℓ is off by what the missing commands would have
/// moved it, and that decays as e^(−t/τ̂) (θ_ℓ's offset cancels in Δ²).
pub const SETTLE_TAUS: f64 = 3.0;

/// τ̂ grid (s): one tick (0.002, the parameter's least, for a robot that
/// follows at once), then 0.01 … 0.4 in 0.01 steps.
fn tau_grid() -> impl Iterator<Item = f64> {
    std::iter::once(0.002).chain((1..=40).map(|step| f64::from(step) * 0.01))
}

/// Fits ŝ, b̂, τ̂ to `ticks` (see the module docs).
///
/// # Errors
/// Too few samples, or a run without enough turning.
pub fn fit_bap(ticks: &[BapTick]) -> Result<BapFit, BapFitError> {
    let mut best: Option<BapFit> = None;
    let mut last_err = BapFitError::NotExcited;
    for tau_hat in tau_grid() {
        match fit_at(ticks, tau_hat) {
            Ok(fit) => {
                if best.is_none_or(|b| fit.r_squared > b.r_squared) {
                    best = Some(fit);
                }
            }
            Err(e) => last_err = e,
        }
    }
    best.ok_or(last_err)
}

/// The regression's row from three consecutive samples' [δ, θ_ℓ, ω_ℓ],
/// oldest first: the regressors [Δ²θ_ℓ, Δ²ω_ℓ] and the target Δ²δ of
/// Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ (the fit here and the online estimate of
/// [`crate::barrier_rls`] regress the same model).
#[must_use]
pub fn second_differences(w: [[f64; 3]; 3]) -> ([f64; 2], f64) {
    let d2 = |i: usize| w[2][i] - 2.0 * w[1][i] + w[0][i];
    ([d2(1), d2(2)], d2(0))
}

/// The least-squares ŝ, b̂ at a given τ̂.
///
/// # Errors
/// Too few samples, or a run without enough turning.
pub fn fit_at(ticks: &[BapTick], tau_hat: f64) -> Result<BapFit, BapFitError> {
    let g = PredictorGains {
        s_hat: 1.0,
        b_hat: 0.0,
        tau_hat,
    };
    let mut lag = BapPredictor::default();
    // (δ, θ_ℓ, ω_ℓ) at each sample, before the tick's lag update (as the
    // controller takes them), with the stretch between gaps it lies in
    // and whether the lag model had settled there.
    let mut samples: Vec<([f64; 3], u32, bool)> = Vec::new();
    let mut last_f: Option<[f64; 4]> = None;
    let (mut stretch, mut since_gap_s) = (0u32, f64::INFINITY);
    let mut last_cmd = 0.0;
    for t in ticks {
        if t.gap {
            stretch += 1;
            since_gap_s = 0.0;
        }
        if last_f != Some(t.f) {
            let settled = since_gap_s >= SETTLE_TAUS * tau_hat;
            samples.push((
                [heading_component(&t.f), lag.theta_lag, lag.omega_lag],
                stretch,
                settled,
            ));
            last_f = Some(t.f);
        }
        // Across a gap the last command known is held.
        let cmd = if t.gap { last_cmd } else { t.omega_cmd };
        lag.follow_command(cmd, t.dt_s, &g);
        last_cmd = t.omega_cmd;
        since_gap_s += t.dt_s;
    }
    if samples.len() < 8 {
        return Err(BapFitError::TooFewSamples {
            samples: samples.len(),
        });
    }
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz, mut szz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let usable = samples
        .windows(3)
        .filter(|w| w[0].1 == w[2].1 && w.iter().all(|s| s.2));
    for w in usable {
        let ([x, y], z) = second_differences([w[0].0, w[1].0, w[2].0]);
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
        sxz += x * z;
        syz += y * z;
        szz += z * z;
    }
    let det = sxx * syy - sxy * sxy;
    if sxx < 1e-12 || det.abs() < 1e-30 {
        return Err(BapFitError::NotExcited);
    }
    let s_hat = (sxz * syy - syz * sxy) / det;
    let b_hat = (syz * sxx - sxz * sxy) / det;
    let explained = s_hat * sxz + b_hat * syz;
    let r_squared = if szz > 0.0 { explained / szz } else { 0.0 };
    Ok(BapFit {
        s_hat,
        b_hat,
        tau_hat,
        samples: samples.len(),
        r_squared,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier_predictive::HEADING_DIRECTION;

    /// A run in a world of the model's own making: the robot lags its
    /// command with τ = 0.12 s, the person turns at a varying rate, the
    /// chambers follow δ = 800(θ_r − θ_h) + 60(ω_r − ω_h), 10 Hz samples.
    fn synthetic(tau: f64, noise: bool) -> Vec<BapTick> {
        let g = PredictorGains {
            s_hat: 1.0,
            b_hat: 0.0,
            tau_hat: tau,
        };
        let mut robot = BapPredictor::default();
        let mut ticks = Vec::new();
        let mut held = [0.0; 4];
        for k in 0..6000u32 {
            let t = f64::from(k) * 0.002;
            let (theta_h, omega_h) = (
                0.3 * t + 0.1 * (0.5 * t).sin(),
                0.3 + 0.05 * (0.5 * t).cos(),
            );
            if k % 50 == 0 {
                let delta =
                    800.0 * (robot.theta_lag - theta_h) + 60.0 * (robot.omega_lag - omega_h);
                let wobble = if noise {
                    0.5 * (f64::from(k) * 1.7).sin()
                } else {
                    0.0
                };
                held = std::array::from_fn(|i| -20.0 + HEADING_DIRECTION[i] * (delta + wobble));
            }
            let omega_cmd = 0.3 + 0.6 * (2.1 * t).sin() + 0.3 * (5.3 * t).cos();
            ticks.push(BapTick {
                dt_s: 0.002,
                omega_cmd,
                f: held,
                gap: false,
            });
            robot.follow_command(omega_cmd, 0.002, &g);
        }
        ticks
    }

    #[test]
    fn recovers_the_constants_of_a_world_of_its_own_model() {
        let fit = fit_bap(&synthetic(0.12, false)).expect("fit");
        assert!((fit.tau_hat - 0.12).abs() < 0.011, "{fit:?}");
        assert!((fit.s_hat - 800.0).abs() < 40.0, "{fit:?}");
        assert!((fit.b_hat - 60.0).abs() < 15.0, "{fit:?}");
        assert!(fit.r_squared > 0.99, "{fit:?}");
        // A little sensor wobble costs little.
        let noisy = fit_bap(&synthetic(0.12, true)).expect("fit");
        assert!((noisy.s_hat - 800.0).abs() < 80.0, "{noisy:?}");
    }

    /// Rows dropped in bursts (a recorder on a starved machine): the gap
    /// is carried on the time between the rows kept, and the fit still
    /// finds the constants; without marking the gaps it does not.
    #[test]
    fn a_log_with_gaps_still_gives_its_constants() {
        let all = synthetic(0.12, false);
        let mut kept: Vec<BapTick> = Vec::new();
        let mut missing_s = 0.0;
        for (i, t) in all.iter().enumerate() {
            if (300..360).contains(&(i % 1000)) {
                missing_s += t.dt_s;
                continue;
            }
            kept.push(BapTick {
                dt_s: t.dt_s + missing_s,
                gap: missing_s > 0.0,
                ..*t
            });
            missing_s = 0.0;
        }
        let fit = fit_at(&kept, 0.12).expect("fit");
        assert!((fit.s_hat - 800.0).abs() < 40.0, "{fit:?}");
        assert!((fit.b_hat - 60.0).abs() < 15.0, "{fit:?}");
        assert!(fit.r_squared > 0.98, "{fit:?}");
        let unmarked: Vec<BapTick> = kept.iter().map(|t| BapTick { gap: false, ..*t }).collect();
        let naive = fit_at(&unmarked, 0.12).expect("fit");
        assert!(
            naive.r_squared < fit.r_squared - 0.05,
            "{naive:?} against {fit:?}"
        );
    }

    #[test]
    fn a_still_robot_or_a_short_run_is_refused() {
        let still: Vec<BapTick> = (0..3000)
            .map(|k| BapTick {
                dt_s: 0.002,
                omega_cmd: 0.0,
                f: [f64::from(k / 50); 4],
                gap: false,
            })
            .collect();
        assert_eq!(fit_bap(&still), Err(BapFitError::NotExcited));
        assert_eq!(
            fit_bap(&still[..200]),
            Err(BapFitError::TooFewSamples { samples: 4 })
        );
    }
}
