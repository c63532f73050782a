//! The predictive BAP's force prediction (`docs/controller.md`,
//! "The predictive BAP"). The paper's barrier (DESIGN §3 step 3) reads the
//! held sample f, which at 10 Hz is up to 100 ms old and, through the
//! robot's ~0.1 s lag, says nothing of where the command being sent now will
//! put the chambers. Near the boundary the barrier is a stiff heading spring,
//! and a sampled spring is passive only with damping above K·T/2
//! (Colgate–Schenkel): the paper's law at 10 Hz can do worse than no
//! barrier. This predictor gives the barrier the forces expected when the
//! current command takes effect instead:
//!
//! - after the velocity update, a lag model of the robot:
//!   ω_ℓ += (v_z − ω_ℓ)·dt/τ̂, θ_ℓ += ω_ℓ·dt;
//! - on each new sample j (at tick k_j): δʲ = ¼·d·fʲ and the person's yaw
//!   rate ω̂_h = Δθ_ℓ/T_j + (b̂·Δω_ℓ − Δδ)/(ŝ·T_j) from the differences to
//!   sample j−1;
//! - every tick k: Δe = θ_k − θ_ℓ(k_j) − ω̂_h·((k − k_j)·dt + τ̂),
//!   Δω = v_z,k − ω_ℓ(k_j), f̂_i = f_iʲ + d_i·(ŝ·Δe + b̂·Δω),
//!
//! with d = [−1, 1, 1, −1] (the sign of ∂f/∂θ, eq. partialf_partialtheta).
//!
//! A new sample is recognised by its forces differing (bit for bit) from
//! the held ones: the controller's input carries no sample flag (the
//! sample-and-hold of DESIGN §2 hides it). A sample that repeats the last
//! one exactly is taken as no sample; the prediction then runs on from the
//! older one over a longer (k − k_j), which is the same model.

use serde::{Deserialize, Serialize};

/// d of the prediction: the direction in which a heading error moves the
/// chambers (P1, P4 left; P2, P3 right; DESIGN §7 property (iii)).
pub const HEADING_DIRECTION: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];

/// The model constants of the prediction (ŝ, b̂, τ̂).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictorGains {
    /// ŝ (N/rad), > 0.
    pub s_hat: f64,
    /// b̂ (N·s/rad).
    pub b_hat: f64,
    /// τ̂ (s), > 0.
    pub tau_hat: f64,
}

/// One tick's inputs at the barrier step (DESIGN §3 step 3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PredictorInput {
    /// The held chamber forces f (N).
    pub f: [f64; 4],
    /// The controller's heading θ_k (rad), before this tick's pose update.
    pub theta_k: f64,
    /// The admittance's yaw rate v_z,k (rad/s), before this tick's update:
    /// the command the robot is following now.
    pub v_z: f64,
}

/// What the prediction gives the barrier.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Prediction {
    /// f̂ (N): the chamber forces predicted for when the command takes effect.
    pub f_hat: [f64; 4],
    /// This tick took a new sample.
    pub new_sample: bool,
}

/// The predictor's state; it serialises with the controller's.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct BapPredictor {
    /// ω_ℓ (rad/s): the lag model's yaw rate.
    pub omega_lag: f64,
    /// θ_ℓ (rad): the lag model's heading.
    pub theta_lag: f64,
    /// Whether any sample has been seen.
    pub have_sample: bool,
    /// fʲ (N): the last sample.
    pub f_sample: [f64; 4],
    /// δʲ = ¼·d·fʲ (N).
    pub delta_sample: f64,
    /// θ_ℓ(k_j) (rad).
    pub theta_lag_sample: f64,
    /// ω_ℓ(k_j) (rad/s).
    pub omega_lag_sample: f64,
    /// (k − k_j)·dt (s): time since the last sample, summed over the ticks'
    /// real dt (a late tick counts what it integrated).
    pub since_sample_s: f64,
    /// ω̂_h (rad/s): the person's yaw-rate estimate.
    pub omega_person: f64,
}

/// δ = ¼·d·f (N): the heading part of a set of chamber forces.
#[must_use]
pub fn heading_component(f: &[f64; 4]) -> f64 {
    0.25 * f
        .iter()
        .zip(HEADING_DIRECTION)
        .map(|(fi, di)| fi * di)
        .sum::<f64>()
}

impl BapPredictor {
    /// The prediction of tick k (barrier step). Allocation-free.
    pub fn step(&mut self, input: &PredictorInput, g: &PredictorGains) -> Prediction {
        let new_sample = !self.have_sample || !same_bits(&input.f, &self.f_sample);
        if new_sample {
            self.take_sample(&input.f, g);
        }
        let horizon_s = self.since_sample_s + g.tau_hat;
        let de = input.theta_k - self.theta_lag_sample - self.omega_person * horizon_s;
        let dw = input.v_z - self.omega_lag_sample;
        let shift = g.s_hat * de + g.b_hat * dw;
        let f_hat = std::array::from_fn(|i| self.f_sample[i] + HEADING_DIRECTION[i] * shift);
        Prediction { f_hat, new_sample }
    }

    /// The lag model after the velocity update (DESIGN §3 step 5) on the
    /// new command's yaw rate `v_z_next` over `dt_s`. The gain dt/τ̂ is
    /// capped at 1 so a late tick (dt > τ̂) cannot overshoot the command.
    pub fn follow_command(&mut self, v_z_next: f64, dt_s: f64, g: &PredictorGains) {
        let gain = (dt_s / g.tau_hat).min(1.0);
        self.omega_lag += (v_z_next - self.omega_lag) * gain;
        self.theta_lag += self.omega_lag * dt_s;
        self.since_sample_s += dt_s;
    }

    /// Takes sample j: the person's yaw-rate estimate from the differences
    /// to sample j−1 (0 for the first sample, which has none).
    fn take_sample(&mut self, f: &[f64; 4], g: &PredictorGains) {
        let delta = heading_component(f);
        let t_j = self.since_sample_s;
        self.omega_person = if self.have_sample && t_j > 0.0 {
            let d_theta = self.theta_lag - self.theta_lag_sample;
            let d_omega = self.omega_lag - self.omega_lag_sample;
            let d_delta = delta - self.delta_sample;
            d_theta / t_j + (g.b_hat * d_omega - d_delta) / (g.s_hat * t_j)
        } else {
            0.0
        };
        self.have_sample = true;
        self.f_sample = *f;
        self.delta_sample = delta;
        self.theta_lag_sample = self.theta_lag;
        self.omega_lag_sample = self.omega_lag;
        self.since_sample_s = 0.0;
    }
}

fn same_bits(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(test)]
#[path = "predictive_tests.rs"]
mod tests;
