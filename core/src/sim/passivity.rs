//! The paper's passivity claim (Theorem 1, DESIGN §3) audited along a run
//! with its storage function L = ½ vᵀ M v + W (eq. storage_function).
//!
//! Two statements are checked tick by tick:
//! - the admittance alone, with K = ½ vᵀ M v and the whole input
//!   u = u_h + F_v: over each exact ZOH step K gains no more than the port
//!   supplies, ∫ v·u dt, and no more than ¼ uᵀ (ζD)⁻¹ u dt (the
//!   completed square of eq. storage_function_der_3). This holds exactly for
//!   the discrete controller, whatever the world does;
//! - the full storage L = K + W against the person's port alone:
//!   L(t) − L(0) ≤ ∫ v·u_h dt (argument 1 of the theorem) and
//!   L(t) ≤ L(0) + ∫ ¼ u_hᵀ D_d⁻¹ u_h dt (eq. storage_function_int_1). The
//!   proof assumes dW/dt ≈ ∂W/∂θ · θ̇; in the simulator W also changes
//!   when the person's hand moves, so this one is a measurement, and holds
//!   where the assumption does (the hand still, the robot turning).

use serde::{Deserialize, Serialize};

use crate::admittance::{TickOutput, zoh_port_work};
use crate::params::Params;

/// L = ½ vᵀ M v + W (J) for the admittance state `v` and potential `w_j`.
#[must_use]
pub fn storage_j(v: &[f64; 3], w_j: f64, p: &Params) -> f64 {
    kinetic_j(v, p) + w_j
}

/// ½ vᵀ M v (J).
#[must_use]
pub fn kinetic_j(v: &[f64; 3], p: &Params) -> f64 {
    let m = p.inertia();
    0.5 * (0..3).map(|j| m[j] * v[j] * v[j]).sum::<f64>()
}

/// ∫₀^dt v(t) dt over the exact ZOH step of M v̇ + c v = u from `v`.
fn velocity_integral(v: f64, u: f64, c: f64, m: f64, dt: f64) -> f64 {
    let v_inf = u / c;
    let a = (-c * dt / m).exp();
    v_inf * dt + (v - v_inf) * (1.0 - a) * m / c
}

/// Running audit of one run. Margins are "allowed minus used" in J; a
/// negative margin is a violation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PassivityAudit {
    params: Params,
    v_prev: [f64; 3],
    initial_storage_j: Option<f64>,
    /// Work of the person's wrench on the admittance, Σ u_h·∫v dt (J).
    pub human_work_j: f64,
    /// Work of the barrier torque, Σ F_v·∫ω dt (J).
    pub barrier_work_j: f64,
    /// Σ ¼ u_hᵀ (ζD)⁻¹ u_h dt (J), the right side of eq. storage_function_int_1.
    pub human_bound_j: f64,
    /// The latest L (J).
    pub storage_j: f64,
    /// Smallest per-step margin of ΔK ≤ ∫ v·u dt.
    pub min_step_supply_margin_j: f64,
    /// Smallest per-step margin of ΔK ≤ ¼ uᵀ (ζD)⁻¹ u dt.
    pub min_step_bound_margin_j: f64,
    /// Smallest margin of L(t) − L(0) ≤ ∫ v·u_h dt.
    pub min_storage_margin_j: f64,
    /// Smallest margin of L(t) ≤ L(0) + ∫ ¼ u_hᵀ D_d⁻¹ u_h dt.
    pub min_storage_bound_margin_j: f64,
    /// Time (s) of the worst `min_storage_margin_j`.
    pub worst_storage_time_s: f64,
}

impl PassivityAudit {
    /// An audit of a controller with `params` starting from rest.
    #[must_use]
    pub fn new(params: Params) -> Self {
        Self {
            params,
            v_prev: [0.0; 3],
            initial_storage_j: None,
            human_work_j: 0.0,
            barrier_work_j: 0.0,
            human_bound_j: 0.0,
            storage_j: 0.0,
            min_step_supply_margin_j: f64::INFINITY,
            min_step_bound_margin_j: f64::INFINITY,
            min_storage_margin_j: f64::INFINITY,
            min_storage_bound_margin_j: f64::INFINITY,
            worst_storage_time_s: 0.0,
        }
    }

    /// Takes tick k at `time_s`: L_k = K(v_k) + W(f_k) is checked against
    /// the supply so far, then the step v_k → v_{k+1}.
    pub fn push(&mut self, time_s: f64, tick: &TickOutput) {
        let p = &self.params;
        let (m, d) = (p.inertia(), p.damping());
        let v0 = self.v_prev;
        // The storage at t_k, before this tick's step.
        let l_k = storage_j(&v0, tick.w, p);
        let l_0 = *self.initial_storage_j.get_or_insert(l_k);
        self.storage_j = l_k;
        let margin = l_0 + self.human_work_j - l_k;
        if margin < self.min_storage_margin_j {
            self.min_storage_margin_j = margin;
            self.worst_storage_time_s = time_s;
        }
        self.min_storage_bound_margin_j = self
            .min_storage_bound_margin_j
            .min(l_0 + self.human_bound_j - l_k);
        // The step k → k+1.
        let dt = tick.dt_s;
        let (mut supply, mut bound) = (0.0, 0.0);
        for j in 0..3 {
            let c = tick.zeta * d[j];
            supply += zoh_port_work(v0[j], tick.u[j], c, m[j], dt);
            bound += 0.25 * tick.u[j] * tick.u[j] / c * dt;
            let integral = velocity_integral(v0[j], tick.u[j], c, m[j], dt);
            self.human_work_j += tick.u_h[j] * integral;
            self.human_bound_j += 0.25 * tick.u_h[j] * tick.u_h[j] / c * dt;
            if j == 2 {
                self.barrier_work_j += tick.f_v * integral;
            }
        }
        let gain = kinetic_j(&tick.v, p) - kinetic_j(&v0, p);
        // Rounding: K and the supply are sums of terms up to ~10 J.
        self.min_step_supply_margin_j = self.min_step_supply_margin_j.min(supply - gain);
        self.min_step_bound_margin_j = self.min_step_bound_margin_j.min(bound - gain);
        self.v_prev = tick.v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::admittance::{Controller, ControllerInput};

    #[test]
    fn a_constant_pull_far_from_the_barrier_is_passive() {
        let p = Params::default();
        let mut c = Controller::new(p).expect("valid");
        let mut audit = PassivityAudit::new(p);
        let f = [-5.0; 4];
        let u_h = crate::mighty::WrenchMap::default().apply(&f);
        for k in 0..1000u32 {
            let out = c.step(&ControllerInput {
                u_h,
                f,
                dt_s: 0.002,
            });
            audit.push(f64::from(k) * 0.002, &out);
        }
        assert!(audit.min_step_supply_margin_j >= -1e-12);
        assert!(audit.min_step_bound_margin_j >= -1e-12);
        assert!(audit.min_storage_margin_j >= -1e-9, "{audit:?}");
        assert!(audit.min_storage_bound_margin_j >= -1e-9);
        // W = 0 here, so L is the kinetic energy, fed by the person's work.
        assert!(audit.storage_j > 0.0 && audit.human_work_j > audit.storage_j);
        assert_eq!(audit.barrier_work_j, 0.0);
    }

    #[test]
    fn velocity_integral_matches_quadrature() {
        let (v0, u, c, m, dt) = (0.3, 4.0, 7.0, 13.0, 0.05);
        let n = 100_000;
        let h = dt / f64::from(n);
        let v_inf = u / c;
        let sum: f64 = (0..n)
            .map(|i| {
                let t = (f64::from(i) + 0.5) * h;
                (v_inf + (v0 - v_inf) * (-c * t / m).exp()) * h
            })
            .sum();
        assert!((velocity_integral(v0, u, c, m, dt) - sum).abs() < 1e-12);
    }
}
