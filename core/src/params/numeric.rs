//! The sixteen numeric parameters of DESIGN §6 as one table: name, the
//! paper's symbol, unit, sign rule and accessors. Validation, patching, the
//! dashboard's editor and the tests all walk this table, so a parameter is
//! added in one place.

use super::{Params, ParamsPatch};

/// The sign rule of a numeric parameter (DESIGN §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// Finite and > 0: inertias, dampings, gains, distances, limits.
    Positive,
    /// Finite and < 0: the detachment threshold `f_min`.
    Negative,
}

impl Sign {
    /// The rule in words, as errors state it.
    #[must_use]
    pub const fn rule(self) -> &'static str {
        match self {
            Self::Positive => "must be finite and > 0",
            Self::Negative => "must be finite and < 0",
        }
    }

    /// Whether `value` keeps the rule (NaN and ±∞ never do).
    #[must_use]
    pub fn holds(self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Self::Positive => value > 0.0,
                Self::Negative => value < 0.0,
            }
    }
}

/// One numeric parameter and how to reach it in [`Params`] and
/// [`ParamsPatch`].
#[derive(Debug, Clone, Copy)]
pub struct NumericParam {
    /// DESIGN §6 name: the JSON key.
    pub name: &'static str,
    /// The paper's symbol (for labels).
    pub symbol: &'static str,
    /// SI unit, empty for a pure number.
    pub unit: &'static str,
    /// Its sign rule.
    pub sign: Sign,
    get: fn(&Params) -> f64,
    set: fn(&mut Params, f64),
    in_patch: fn(&ParamsPatch) -> Option<f64>,
    put: fn(&mut ParamsPatch, f64),
}

impl NumericParam {
    /// The parameter's value in `p`.
    #[must_use]
    pub fn get(&self, p: &Params) -> f64 {
        (self.get)(p)
    }

    /// Sets the parameter in `p` (not validated).
    pub fn set(&self, p: &mut Params, value: f64) {
        (self.set)(p, value);
    }

    /// The value `patch` gives this parameter, if any.
    #[must_use]
    pub fn in_patch(&self, patch: &ParamsPatch) -> Option<f64> {
        (self.in_patch)(patch)
    }

    /// A patch that sets only this parameter.
    #[must_use]
    pub fn patch(&self, value: f64) -> ParamsPatch {
        let mut patch = ParamsPatch::default();
        (self.put)(&mut patch, value);
        patch
    }
}

macro_rules! numeric_params {
    ($( $name:ident : $symbol:literal, $unit:literal, $sign:ident; )*) => {
        /// Every numeric parameter of DESIGN §6, in its order.
        pub const NUMERIC_PARAMS: &[NumericParam] = &[$(
            NumericParam {
                name: stringify!($name),
                symbol: $symbol,
                unit: $unit,
                sign: Sign::$sign,
                get: |p| p.$name,
                set: |p, v| p.$name = v,
                in_patch: |patch| patch.$name,
                put: |patch, v| patch.$name = Some(v),
            },
        )*];
    };
}

numeric_params! {
    mass_xy: "M_d", "kg", Positive;
    inertia_theta: "m_θ", "kg·m²", Positive;
    damping_xy: "D_1", "N·s/m", Positive;
    damping_theta: "d_θ", "N·m·s/rad", Positive;
    zeta_low: "ζ_low", "", Positive;
    zeta_high: "ζ_high", "", Positive;
    lambda: "λ", "1/W", Positive;
    k1: "k1", "", Positive;
    k2: "k2", "", Positive;
    f0: "f0", "N", Positive;
    beta: "β", "m", Positive;
    kappa: "κ", "N/m", Positive;
    f_min: "f_min", "N", Negative;
    tau_v_max: "τ_v,max", "N·m", Positive;
    v_max_xy: "v_max", "m/s", Positive;
    omega_max: "ω_max", "rad/s", Positive;
}

#[cfg(test)]
mod tests {
    use super::super::PARAM_NAMES;
    use super::*;

    #[test]
    fn the_table_is_every_numeric_name_in_design_order() {
        let names: Vec<&str> = NUMERIC_PARAMS.iter().map(|f| f.name).collect();
        let numeric: Vec<&str> = PARAM_NAMES
            .iter()
            .copied()
            .filter(|n| !matches!(*n, "bap" | "damping_mode"))
            .collect();
        assert_eq!(names, numeric);
    }

    #[test]
    fn accessors_reach_their_own_field_only() {
        for (i, f) in NUMERIC_PARAMS.iter().enumerate() {
            let mut p = Params::default();
            f.set(&mut p, 123.25);
            assert_eq!(f.get(&p).to_bits(), 123.25_f64.to_bits(), "{}", f.name);
            let patch = f.patch(7.5);
            for (j, g) in NUMERIC_PARAMS.iter().enumerate() {
                let expect = (i == j).then_some(7.5);
                assert_eq!(g.in_patch(&patch), expect, "{} in {}", g.name, f.name);
                if i != j {
                    assert_eq!(g.get(&p), g.get(&Params::default()), "{}", g.name);
                }
            }
            let json = serde_json::to_value(patch).expect("ser");
            assert_eq!(json, serde_json::json!({ f.name: 7.5 }));
        }
    }

    #[test]
    fn sign_rules() {
        assert!(Sign::Positive.holds(1e-9) && !Sign::Positive.holds(0.0));
        assert!(Sign::Negative.holds(-1.0) && !Sign::Negative.holds(0.0));
        for s in [Sign::Positive, Sign::Negative] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(!s.holds(bad), "{s:?} {bad}");
            }
        }
    }
}
