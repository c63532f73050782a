//! The online estimate of the predictive BAP's ŝ and b̂ (
//! `bap_mode = "adaptive"`; `docs/controller.md`, "The online estimate").
//!
//! Between sensor samples j−2, j−1, j the chamber heading component
//! δ = ¼·d·f moves with the robot's lagged heading and yaw rate as
//! Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ (the model `tandem calibrate bap` fits offline;
//! the person's own rate drops out of the second difference while it is
//! steady). This is that regression as recursive least squares with
//! exponential forgetting, one update per new sample, allocation-free.
//!
//! What it hands the barrier is biased: ŝ two standard errors low, b̂
//! two standard errors high. That is the opposite of the side the offline
//! calibration takes (ŝ high, b̂ low: docs/controller.md, "The safe
//! side", shown on a population after this rule was set); the adaptive
//! mode keeps its own rule and its own figures until it is measured again. Until the
//! estimate has converged (enough excited samples, ŝ known to within
//! [`CONVERGED_REL_SE`], both inside their parameter envelopes) it hands
//! nothing, and the controller falls back to the paper's law.

use serde::{Deserialize, Serialize};

use crate::barrier::calibration::second_differences;
use crate::barrier::predictive::PredictorGains;

/// Forgetting factor λ per sample: memory of about 1/(1−λ) = 50 samples
/// (5 s at 10 Hz, 1 s at 50 Hz).
pub const FORGETTING: f64 = 0.98;
/// Updates with less excitation than this (|Δ²θ_ℓ| in rad plus
/// |Δ²ω_ℓ|·1 s in rad/s) are skipped: without excitation a forgetting
/// least squares winds its covariance up.
pub const MIN_EXCITATION: f64 = 1e-6;
/// Excited updates needed before the estimate may be used.
pub const MIN_UPDATES: u32 = 20;
/// The estimate is used once ŝ's standard error is below this fraction of ŝ.
pub const CONVERGED_REL_SE: f64 = 0.25;
/// Standard errors of the safe-side bias (ŝ low, b̂ high).
pub const SAFE_SIDE_SE: f64 = 2.0;
/// The initial covariance (a flat prior on ŝ, b̂).
const P0: f64 = 1e8;
/// ŝ's envelope (N/rad): the parameter's (`core/src/params/numeric.rs`;
/// a test holds them equal). A constant, not a lookup, on the control path.
const S_RANGE: (f64, f64) = (1.0, 100_000.0);
/// b̂'s envelope (N·s/rad): the parameter's, likewise.
const B_RANGE: (f64, f64) = (0.01, 10_000.0);

/// The recursive least squares on Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BapRls {
    /// [ŝ, b̂]: the unbiased estimate.
    pub estimate: [f64; 2],
    /// The covariance P (symmetric), in units of the residual variance.
    pub p: [[f64; 2]; 2],
    /// The forgetting-weighted mean squared a-priori residual (N²).
    pub residual_var: f64,
    /// The last three samples' [δ, θ_ℓ, ω_ℓ], oldest first.
    history: [[f64; 3]; 3],
    /// How many of `history` are filled (0..=3).
    filled: u8,
    /// Excited updates made.
    pub updates: u32,
}

impl Default for BapRls {
    fn default() -> Self {
        Self {
            estimate: [0.0; 2],
            p: [[P0, 0.0], [0.0, P0]],
            residual_var: 0.0,
            history: [[0.0; 3]; 3],
            filled: 0,
            updates: 0,
        }
    }
}

impl BapRls {
    /// Takes sample j: its heading component δ and the lag model's θ_ℓ, ω_ℓ
    /// at its tick. A non-finite value is ignored (the sample is skipped).
    pub fn sample(&mut self, delta: f64, theta_lag: f64, omega_lag: f64) {
        if !(delta.is_finite() && theta_lag.is_finite() && omega_lag.is_finite()) {
            return;
        }
        self.history = [
            self.history[1],
            self.history[2],
            [delta, theta_lag, omega_lag],
        ];
        self.filled = (self.filled + 1).min(3);
        if self.filled < 3 {
            return;
        }
        let (x, z) = second_differences(self.history);
        if x[0].abs() + x[1].abs() < MIN_EXCITATION {
            return;
        }
        self.update(x, z);
    }

    /// One RLS step with forgetting on regressor `x` and target `z`.
    fn update(&mut self, x: [f64; 2], z: f64) {
        let p = self.p;
        let px = [
            p[0][0] * x[0] + p[0][1] * x[1],
            p[1][0] * x[0] + p[1][1] * x[1],
        ];
        let denom = FORGETTING + x[0] * px[0] + x[1] * px[1];
        if !(denom.is_finite() && denom > 0.0) {
            return;
        }
        let k = [px[0] / denom, px[1] / denom];
        let e = z - (self.estimate[0] * x[0] + self.estimate[1] * x[1]);
        let next = [self.estimate[0] + k[0] * e, self.estimate[1] + k[1] * e];
        let mut np = [[0.0; 2]; 2];
        for (i, row) in np.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = (p[i][j] - k[i] * px[j]) / FORGETTING;
            }
        }
        // Symmetric.
        np[0][1] = 0.5 * (np[0][1] + np[1][0]);
        np[1][0] = np[0][1];
        let ok = next.iter().all(|v| v.is_finite())
            && np.iter().flatten().all(|v| v.is_finite())
            && np[0][0] > 0.0
            && np[1][1] > 0.0;
        if !ok {
            return;
        }
        // Never wider than the prior: scaled as a whole, which keeps P
        // positive definite (clipping an element would not).
        let widest = np[0][0].max(np[1][1]);
        if widest > P0 {
            for v in np.iter_mut().flatten() {
                *v *= P0 / widest;
            }
        }
        // The a-priori residual's weight grows from 1 toward 1 − λ, so the
        // first updates are averaged, not discounted.
        let w = (1.0 - FORGETTING).max(1.0 / f64::from(self.updates + 1));
        self.residual_var += w * (e * e - self.residual_var);
        self.estimate = next;
        self.p = np;
        self.updates += 1;
    }

    /// The standard errors of [ŝ, b̂].
    #[must_use]
    pub fn standard_errors(&self) -> [f64; 2] {
        [
            (self.residual_var * self.p[0][0]).sqrt(),
            (self.residual_var * self.p[1][1]).sqrt(),
        ]
    }

    /// Whether the estimate may be used (see the module's doc).
    #[must_use]
    pub fn converged(&self) -> bool {
        let [s, b] = self.estimate;
        let [se_s, _] = self.standard_errors();
        self.updates >= MIN_UPDATES
            && (S_RANGE.0..=S_RANGE.1).contains(&s)
            && (B_RANGE.0..=B_RANGE.1).contains(&b)
            && se_s < CONVERGED_REL_SE * s
    }

    /// The safe-side gains for the predictor once converged (ŝ low, b̂
    /// high, each kept in its envelope), with the lag τ̂ given; `None`
    /// before (the paper's law then acts).
    #[must_use]
    pub fn gains(&self, tau_hat: f64) -> Option<PredictorGains> {
        if !self.converged() {
            return None;
        }
        let [s, b] = self.estimate;
        let [se_s, se_b] = self.standard_errors();
        Some(PredictorGains {
            s_hat: (s - SAFE_SIDE_SE * se_s).clamp(S_RANGE.0, S_RANGE.1),
            b_hat: (b + SAFE_SIDE_SE * se_b).clamp(B_RANGE.0, B_RANGE.1),
            tau_hat,
        })
    }
}

#[cfg(test)]
#[path = "rls_tests.rs"]
mod tests;
