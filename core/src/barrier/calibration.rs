//! Calibration of the predictive BAP's ŝ, b̂, τ̂ from a recorded run
//! (`tandem calibrate bap`). The predictor's model says the
//! heading part of the chambers, δ = ¼·d·f, moves with the robot's lagged
//! heading and yaw rate against the person's, up to a constant:
//! δ = ŝ(θ_ℓ − θ_h) + b̂(ω_ℓ − ω_h). Second differences over consecutive samples cancel a person
//! turning at a steady rate, leaving the regression
//!
//!   Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ,
//!
//! solved by least squares for each τ̂ on a grid; the τ̂ with the smallest
//! residual wins. θ_ℓ, ω_ℓ are rebuilt from the logged command (the
//! `omega_z` column is v_{k+1}) with the same lag model the controller runs
//! ([`crate::barrier::predictive::BapPredictor::follow_command`]); a new
//! sample is a tick whose forces differ from the last, as in the controller.

use thiserror::Error;

use crate::barrier::predictive::{BapPredictor, PredictorGains, heading_component};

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
    /// The standard errors of ŝ and b̂ (N/rad, N·s/rad): the residual
    /// variance times the diagonal of (XᵀX)⁻¹, over the rows regressed.
    pub standard_errors: [f64; 2],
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
    let mut fitter = BapFitter::grid();
    ticks.iter().for_each(|t| fitter.push(t));
    fitter.finish()
}

/// The least-squares ŝ, b̂ at a given τ̂.
///
/// # Errors
/// Too few samples, or a run without enough turning.
pub fn fit_at(ticks: &[BapTick], tau_hat: f64) -> Result<BapFit, BapFitError> {
    let mut fitter = BapFitter::at(tau_hat);
    ticks.iter().for_each(|t| fitter.push(t));
    fitter.finish()
}

/// The fit in one pass over the ticks, holding no more than each τ̂'s
/// last three samples and its sums: an hour of trial (1.8 M rows) costs
/// what a second does. One [`TauFit`] per τ̂ of the grid, or one τ̂.
#[derive(Debug, Clone)]
pub struct BapFitter {
    fits: Vec<TauFit>,
}

impl BapFitter {
    /// Every τ̂ of the grid; [`Self::finish`] takes the best R².
    #[must_use]
    pub fn grid() -> Self {
        Self {
            fits: tau_grid().map(TauFit::new).collect(),
        }
    }

    /// The one τ̂ given.
    #[must_use]
    pub fn at(tau_hat: f64) -> Self {
        Self {
            fits: vec![TauFit::new(tau_hat)],
        }
    }

    /// The next tick.
    pub fn push(&mut self, t: &BapTick) {
        for f in &mut self.fits {
            f.push(t);
        }
    }

    /// The fit with the best R².
    ///
    /// # Errors
    /// Too few samples, or a run without enough turning (at every τ̂).
    pub fn finish(&self) -> Result<BapFit, BapFitError> {
        let mut best: Option<BapFit> = None;
        let mut last_err = BapFitError::NotExcited;
        for f in &self.fits {
            match f.finish() {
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
}

/// The regression's row from three consecutive samples' [δ, θ_ℓ, ω_ℓ],
/// oldest first: the regressors [Δ²θ_ℓ, Δ²ω_ℓ] and the target Δ²δ of
/// Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ (the fit here and the online estimate of
/// [`crate::barrier::rls`] regress the same model).
#[must_use]
pub fn second_differences(w: [[f64; 3]; 3]) -> ([f64; 2], f64) {
    let d2 = |i: usize| w[2][i] - 2.0 * w[1][i] + w[0][i];
    ([d2(1), d2(2)], d2(0))
}

/// A sample: (δ, θ_ℓ, ω_ℓ) before the tick's lag update (as the
/// controller takes them), the stretch between gaps it lies in, and
/// whether the lag model had settled there.
type Sample = ([f64; 3], u32, bool);

/// The regression at one τ̂, fed tick by tick.
#[derive(Debug, Clone)]
pub struct TauFit {
    gains: PredictorGains,
    lag: BapPredictor,
    last_f: Option<[f64; 4]>,
    stretch: u32,
    since_gap_s: f64,
    last_cmd: f64,
    /// The last three samples, oldest first.
    window: [Sample; 3],
    samples: usize,
    /// Rows regressed (second differences taken).
    rows: usize,
    /// Σx², Σxy, Σy², Σxz, Σyz, Σz² of x = Δ²θ_ℓ, y = Δ²ω_ℓ, z = Δ²δ.
    sums: [f64; 6],
}

impl TauFit {
    /// Nothing seen yet, at `tau_hat`.
    #[must_use]
    pub fn new(tau_hat: f64) -> Self {
        Self {
            gains: PredictorGains {
                s_hat: 1.0,
                b_hat: 0.0,
                tau_hat,
            },
            lag: BapPredictor::default(),
            last_f: None,
            stretch: 0,
            since_gap_s: f64::INFINITY,
            last_cmd: 0.0,
            window: [([0.0; 3], 0, false); 3],
            samples: 0,
            rows: 0,
            sums: [0.0; 6],
        }
    }

    /// The next tick: a new sample (forces that differ from the last)
    /// adds its second difference when its window lies in one stretch,
    /// settled; then the lag model follows the command.
    pub fn push(&mut self, t: &BapTick) {
        let tau_hat = self.gains.tau_hat;
        if t.gap {
            self.stretch += 1;
            self.since_gap_s = 0.0;
        }
        if self.last_f != Some(t.f) {
            let settled = self.since_gap_s >= SETTLE_TAUS * tau_hat;
            let sample = (
                [
                    heading_component(&t.f),
                    self.lag.theta_lag,
                    self.lag.omega_lag,
                ],
                self.stretch,
                settled,
            );
            self.window = [self.window[1], self.window[2], sample];
            self.samples += 1;
            let w = &self.window;
            if self.samples >= 3 && w[0].1 == w[2].1 && w.iter().all(|s| s.2) {
                let ([x, y], z) = second_differences([w[0].0, w[1].0, w[2].0]);
                self.rows += 1;
                for (sum, term) in
                    self.sums
                        .iter_mut()
                        .zip([x * x, x * y, y * y, x * z, y * z, z * z])
                {
                    *sum += term;
                }
            }
            self.last_f = Some(t.f);
        }
        // Across a gap the last command known is held.
        let cmd = if t.gap { self.last_cmd } else { t.omega_cmd };
        self.lag.follow_command(cmd, t.dt_s, &self.gains);
        self.last_cmd = t.omega_cmd;
        self.since_gap_s += t.dt_s;
    }

    /// The least-squares ŝ, b̂ of what was pushed.
    ///
    /// # Errors
    /// Too few samples, or a run without enough turning.
    pub fn finish(&self) -> Result<BapFit, BapFitError> {
        if self.samples < 8 {
            return Err(BapFitError::TooFewSamples {
                samples: self.samples,
            });
        }
        let [sxx, sxy, syy, sxz, syz, szz] = self.sums;
        let det = sxx * syy - sxy * sxy;
        if sxx < 1e-12 || det.abs() < 1e-30 {
            return Err(BapFitError::NotExcited);
        }
        let s_hat = (sxz * syy - syz * sxy) / det;
        let b_hat = (syz * sxx - sxz * sxy) / det;
        let explained = s_hat * sxz + b_hat * syz;
        let r_squared = if szz > 0.0 { explained / szz } else { 0.0 };
        #[allow(clippy::cast_precision_loss)] // rows ≪ 2^52
        let variance = (szz - explained).max(0.0) / (self.rows.max(3) - 2) as f64;
        Ok(BapFit {
            s_hat,
            b_hat,
            tau_hat: self.gains.tau_hat,
            samples: self.samples,
            r_squared,
            standard_errors: [
                (variance * syy / det).abs().sqrt(),
                (variance * sxx / det).abs().sqrt(),
            ],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::predictive::HEADING_DIRECTION;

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
