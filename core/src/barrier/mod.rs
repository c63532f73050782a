//! The barrier artificial potential (BAP) of the paper §IV, DESIGN §3 step 3:
//! the smooth minimum h (eq. smin function), the softmin weights μ, the margin
//! f_m (eq. cost_fm), the potential W (eq. Potential_Function), its derivative
//! (eq. Potential_Function_derivative) and the virtual torque F_v
//! (eqs. virtual_force, chain_rule, partialf_partialtheta).

pub mod calibration;
pub mod calibration_log;
pub mod lag_fit;
pub mod predictive;
pub mod rls;

use crate::params::Params;

/// Where W and ∂W/∂f_m are evaluated as f_m → 0: at least this fraction of
/// f0 (DESIGN §3), so the barrier stays finite once the margin is gone.
pub const F_M_FLOOR_FRACTION: f64 = 1e-3;

/// Everything the barrier computes in one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BarrierOutput {
    /// True margin f_m = h(f) − f_min (N), not floored.
    pub f_m: f64,
    /// Potential W (J) at the floored margin.
    pub w: f64,
    /// ∂W/∂f_m at the floored margin (≤ 0).
    pub dw_dfm: f64,
    /// Softmin weights μ_i = ∂f_m/∂f_i; they sum to one.
    pub mu: [f64; 4],
    /// The virtual torque F_v,z (N·m) after the clamp; 0 with BAP off.
    pub torque_nm: f64,
    /// f_m ≤ 0: the margin of the holding criterion (eq. holding_criterion) is gone.
    pub violated: bool,
}

/// The exponential smooth minimum h(y) = −ln Σ exp(−y_i) and the softmin
/// weights μ, computed around min y so neither overflows for any finite y
/// (log-sum-exp). `h(y) ≤ min y ≤ h(y) + ln 4`.
#[must_use]
pub fn smooth_min(y: &[f64; 4]) -> (f64, [f64; 4]) {
    let m = y.iter().copied().fold(f64::INFINITY, f64::min);
    let e = y.map(|yi| (-(yi - m)).exp());
    let sum: f64 = e.iter().sum(); // ≥ 1: the minimum contributes exp(0)
    (m - sum.ln(), e.map(|ei| ei / sum))
}

/// W(f_m) for f_m < f0, else 0 (eq. Potential_Function). `f_m` must be > 0.
#[must_use]
pub fn potential(f_m: f64, p: &Params) -> f64 {
    if f_m >= p.f0 {
        return 0.0;
    }
    let a = 1.0 / f_m - 1.0 / p.f0;
    let b = f_m - p.f0;
    0.5 * p.k1 * a * a + 0.5 * p.k2 * b * b
}

/// ∂W/∂f_m = (k1/(f0 f_m³) + k2)(f_m − f0) for f_m < f0, else 0
/// (eq. Potential_Function_derivative). `f_m` must be > 0.
#[must_use]
pub fn potential_derivative(f_m: f64, p: &Params) -> f64 {
    if f_m >= p.f0 {
        return 0.0;
    }
    (p.k1 / (p.f0 * f_m * f_m * f_m) + p.k2) * (f_m - p.f0)
}

/// ∂f/∂θ = βκ[−1, 1, 1, −1] (eq. partialf_partialtheta).
#[must_use]
pub fn force_sensitivity_to_yaw(p: &Params) -> [f64; 4] {
    let g = p.beta * p.kappa;
    [-g, g, g, -g]
}

/// One evaluation of the barrier on the chamber forces `f` (N), DESIGN §3
/// step 3. With `p.bap` off the torque is zero but f_m, W and ∂W/∂f_m are
/// still computed for the log.
#[must_use]
pub fn evaluate(f: &[f64; 4], p: &Params) -> BarrierOutput {
    let (h, mu) = smooth_min(f);
    let f_m = h - p.f_min;
    let f_eval = f_m.max(F_M_FLOOR_FRACTION * p.f0);
    let w = potential(f_eval, p);
    let dw_dfm = potential_derivative(f_eval, p);
    let dfm_dtheta: f64 = mu
        .iter()
        .zip(force_sensitivity_to_yaw(p))
        .map(|(m, g)| m * g)
        .sum();
    let torque_nm = if p.bap {
        (-dw_dfm * dfm_dtheta).clamp(-p.tau_v_max, p.tau_v_max)
    } else {
        0.0
    };
    BarrierOutput {
        f_m,
        w,
        dw_dfm,
        mu,
        torque_nm,
        violated: f_m <= 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn smooth_min_by_hand() {
        // Four equal values: h = y − ln 4, μ = 1/4 each.
        let (h, mu) = smooth_min(&[2.0; 4]);
        assert!(close(h, 2.0 - 4f64.ln(), 1e-15));
        assert!(mu.iter().all(|m| close(*m, 0.25, 1e-15)));
        // [0, 1, 2, 3]: Σ e^{-y} = 1 + e^{-1} + e^{-2} + e^{-3}.
        let s = 1.0 + (-1f64).exp() + (-2f64).exp() + (-3f64).exp();
        let (h, mu) = smooth_min(&[0.0, 1.0, 2.0, 3.0]);
        assert!(close(h, -s.ln(), 1e-15));
        assert!(close(mu[0], 1.0 / s, 1e-15));
        assert!(close(mu[3], (-3f64).exp() / s, 1e-15));
    }

    #[test]
    fn potential_by_hand() {
        let p = Params::default(); // k1 10, k2 1, f0 20
        // f_m = 10: W = 5 (0.1 − 0.05)² + 0.5 (−10)² = 0.0125 + 50.
        assert!(close(potential(10.0, &p), 50.0125, 1e-15));
        // ∂W/∂f_m = (10/(20·1000) + 1)(−10) = −10.005.
        assert!(close(potential_derivative(10.0, &p), -10.005, 1e-15));
        assert_eq!(potential(20.0, &p).to_bits(), 0f64.to_bits());
        assert_eq!(potential_derivative(25.0, &p).to_bits(), 0f64.to_bits());
    }

    #[test]
    fn evaluate_by_hand() {
        let p = Params::default();
        // All chambers at −35 N: h = −35 − ln 4, f_m = 13 − ln 4.
        let out = evaluate(&[-35.0; 4], &p);
        let f_m = 13.0 - 4f64.ln();
        assert!(close(out.f_m, f_m, 1e-14));
        // Symmetric μ: μ·∂f/∂θ = 0, so no torque.
        assert!(out.torque_nm.abs() < 1e-15);
        // Right chambers P2, P3 far lower: μ ≈ [0, ½, ½, 0], μ·∂f/∂θ ≈ βκ = 0.8.
        let out = evaluate(&[0.0, -40.0, -40.0, 0.0], &p);
        let f_m = -40.0 - 2f64.ln() + 48.0;
        let dw = (10.0 / (20.0 * f_m.powi(3)) + 1.0) * (f_m - 20.0);
        assert!(close(out.f_m, f_m, 1e-12));
        assert!(close(out.dw_dfm, dw, 1e-12));
        assert!(close(out.torque_nm, -dw * 0.8, 1e-9), "{}", out.torque_nm);
        assert!(out.torque_nm > 0.0, "turn +θ, which raises P2, P3");
        assert!(!out.violated);
    }

    #[test]
    fn floor_clamp_and_bap_off() {
        let p = Params::default();
        let out = evaluate(&[-60.0, 0.0, 0.0, -60.0], &p);
        assert!(out.f_m < 0.0 && out.violated);
        let floor = F_M_FLOOR_FRACTION * p.f0;
        assert!(close(out.w, potential(floor, &p), 1e-15));
        assert!(close(out.dw_dfm, potential_derivative(floor, &p), 1e-15));
        // Left chambers P1, P4 lowest: turn −θ, hard, clamped.
        assert!(
            close(out.torque_nm, -p.tau_v_max, 1e-15),
            "{}",
            out.torque_nm
        );
        let off = evaluate(&[-60.0, 0.0, 0.0, -60.0], &Params { bap: false, ..p });
        assert_eq!(off.torque_nm.to_bits(), 0f64.to_bits());
        assert!(close(off.w, out.w, 0.0) && close(off.f_m, out.f_m, 0.0));
    }

    proptest! {
        #[test]
        fn smooth_min_bounds(y in proptest::array::uniform4(-1e6f64..1e6)) {
            let (h, mu) = smooth_min(&y);
            let m = y.iter().copied().fold(f64::INFINITY, f64::min);
            prop_assert!(h.is_finite());
            prop_assert!(h <= m);
            prop_assert!(m <= h + 4f64.ln() + 1e-9 * m.abs().max(1.0));
            let s: f64 = mu.iter().sum();
            prop_assert!((s - 1.0).abs() < 1e-12);
            prop_assert!(mu.iter().all(|x| (0.0..=1.0).contains(x)));
        }

        #[test]
        fn w_nonnegative_and_zero_exactly_outside(f_m in 1e-3f64..100.0) {
            let p = Params::default();
            let w = potential(f_m, &p);
            prop_assert!(w >= 0.0);
            prop_assert_eq!(w == 0.0, f_m >= p.f0);
            if f_m < p.f0 { prop_assert!(w > 0.0); }
        }

        #[test]
        fn derivative_matches_finite_difference(f_m in 0.5f64..19.9) {
            let p = Params::default();
            let h = 1e-6 * f_m;
            let fd = (potential(f_m + h, &p) - potential(f_m - h, &p)) / (2.0 * h);
            let an = potential_derivative(f_m, &p);
            prop_assert!((fd - an).abs() <= 1e-5 * (1.0 + an.abs()), "fd {} an {}", fd, an);
        }

        #[test]
        fn evaluate_is_finite_and_clamped(f in proptest::array::uniform4(-1e6f64..1e6)) {
            let p = Params::default();
            let out = evaluate(&f, &p);
            prop_assert!(out.f_m.is_finite() && out.w.is_finite() && out.dw_dfm.is_finite());
            prop_assert!(out.torque_nm.abs() <= p.tau_v_max);
            prop_assert!(out.w >= 0.0 && out.dw_dfm <= 0.0);
        }
    }
}
