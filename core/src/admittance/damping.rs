//! The damping factor ζ (paper eqs. Dd, damping_factor; DESIGN §3 step 2).

use crate::params::{DampingMode, Params};

/// ζ for the transferred power `power_w` = v_k · u_h. Only its positive part
/// P⁺ = max(0, P) enters: ζ = ζ_low + (ζ_high − ζ_low) exp(−λ P⁺) in the
/// variable mode, so ζ falls towards ζ_low while the person leads and is
/// ζ_high when they oppose the motion. Fixed modes ignore the power.
#[must_use]
pub fn zeta(power_w: f64, p: &Params) -> f64 {
    match p.damping_mode {
        DampingMode::Variable => {
            let p_plus = power_w.max(0.0);
            p.zeta_low + (p.zeta_high - p.zeta_low) * (-p.lambda * p_plus).exp()
        }
        DampingMode::Low => p.zeta_low,
        DampingMode::High => p.zeta_high,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn by_hand() {
        let p = Params::default(); // 0.1, 1.0, λ 3
        assert!((zeta(0.0, &p) - 1.0).abs() < 1e-15);
        assert!(
            (zeta(-5.0, &p) - 1.0).abs() < 1e-15,
            "opposing power: ζ_high"
        );
        let expect = 0.1 + 0.9 * (-1.5f64).exp();
        assert!((zeta(0.5, &p) - expect).abs() < 1e-15);
        let low = Params {
            damping_mode: DampingMode::Low,
            ..p
        };
        let high = Params {
            damping_mode: DampingMode::High,
            ..p
        };
        assert!((zeta(0.5, &low) - 0.1).abs() < 1e-15);
        assert!((zeta(0.5, &high) - 1.0).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn within_bounds_and_monotone(a in -1e6f64..1e6, b in -1e6f64..1e6) {
            let p = Params::default();
            let (za, zb) = (zeta(a, &p), zeta(b, &p));
            prop_assert!((p.zeta_low..=p.zeta_high).contains(&za));
            if a <= b { prop_assert!(za >= zb); }
        }
    }
}
