//! The numeric parameters of DESIGN §6 as one table, [`super::NUMERIC_PARAMS`],
//! built from the `number` rows of the parameter table (`params/mod.rs`):
//! name, the paper's symbol, unit, sign rule, envelope (lower and upper
//! bound, both inclusive, each with its physical reason) and accessors.
//! Validation, the dashboard's editor, the JSON schema's bounds, the docs'
//! envelope table and the tests all walk it (DESIGN §8, "Envelopes").
//!
//! Why every value needs an upper and a lower bound, not only a sign: the
//! exact ZOH step of DESIGN §3 step 5 divides by ζ·D and takes
//! exp(−ζ D dt / M); with ζ = D = 1e-200 their product underflows to 0 and
//! the command is 0/0 = NaN. With the table's floors, ζ·D ≥ 0.01 · 0.1 =
//! 0.001, M ≥ 0.1, so for any finite input and any dt > 0 both
//! a = exp(−ζ D dt / M) ∈ [0, 1] and (1 − a)·u/(ζ D) are finite, and the
//! step's absolute error stays at f64 rounding of max(|v|, |u|/(ζ D)). The
//! speed limits never exceed the Go1's own (DESIGN §5).

use super::{Params, ParamsPatch};

/// The rule a non-finite value breaks: NaN, ±∞, and `null` in JSON (which
/// a patch reads as NaN, so it is refused here by name, never taken as
/// "absent"; see [`super::ParamsPatch`]).
pub const FINITE_RULE: &str = "must be a finite number (null, NaN and ±∞ are refused)";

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
    /// The least value allowed (inclusive), in `unit`.
    pub min: f64,
    /// The greatest value allowed (inclusive), in `unit`.
    pub max: f64,
    /// Why no lower value is allowed (the docs' "why not lower").
    pub min_why: &'static str,
    /// Why no higher value is allowed (the docs' "why not higher").
    pub max_why: &'static str,
    /// The lower bound as errors state it: number, unit and reason.
    pub min_rule: &'static str,
    /// The upper bound as errors state it: number, unit and reason.
    pub max_rule: &'static str,
    pub(super) get: fn(&Params) -> f64,
    pub(super) set: fn(&mut Params, f64),
    pub(super) in_patch: fn(&ParamsPatch) -> Option<f64>,
    pub(super) put: fn(&mut ParamsPatch, f64),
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

    /// Checks `value` against this parameter's own rules, in order: finite,
    /// the sign, then the envelope. Returns the first rule broken.
    ///
    /// # Errors
    /// The rule `value` breaks, as a fixed string (no allocation: the
    /// control thread validates too).
    pub fn check(&self, value: f64) -> Result<(), &'static str> {
        if !value.is_finite() {
            Err(FINITE_RULE)
        } else if !self.sign.holds(value) {
            Err(self.sign.rule())
        } else if value < self.min {
            Err(self.min_rule)
        } else if value > self.max {
            Err(self.max_rule)
        } else {
            Ok(())
        }
    }
}

/// The row of [`super::NUMERIC_PARAMS`] named `name` (a DESIGN §6 name).
#[must_use]
pub fn numeric_param(name: &str) -> Option<&'static NumericParam> {
    super::NUMERIC_PARAMS.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::super::{NUMERIC_PARAMS, PARAM_NAMES};
    use super::*;

    #[test]
    fn the_table_is_every_numeric_name_in_design_order() {
        let names: Vec<&str> = NUMERIC_PARAMS.iter().map(|f| f.name).collect();
        let numeric: Vec<&str> = PARAM_NAMES
            .iter()
            .copied()
            .filter(|n| !matches!(*n, "bap" | "damping_mode" | "bap_mode"))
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

    /// Every envelope is a real interval inside its sign rule, and each
    /// bound's rule states that bound's number and unit and gives a reason.
    #[test]
    fn envelopes_are_consistent_with_their_rules() {
        for f in NUMERIC_PARAMS {
            assert!(
                f.min.is_finite() && f.max.is_finite() && f.min < f.max,
                "{}",
                f.name
            );
            assert!(f.sign.holds(f.min) && f.sign.holds(f.max), "{}", f.name);
            for (word, bound, rule) in [
                ("at least", f.min, f.min_rule),
                ("at most", f.max, f.max_rule),
            ] {
                let unit = if f.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", f.unit)
                };
                let head = format!("must be {word} {bound:?}{unit} (");
                assert!(rule.starts_with(&head), "{}: {rule:?} vs {head:?}", f.name);
                assert!(
                    rule.ends_with(')') && rule.len() > head.len() + 10,
                    "{}: {rule}",
                    f.name
                );
            }
        }
    }

    #[test]
    fn speed_limits_stay_within_the_go1s_trot_limits() {
        // DESIGN §5: vx −1.1…1.5 m/s, vy ±1.0 m/s, yaw ±4 rad/s.
        let by_name = |n: &str| {
            NUMERIC_PARAMS
                .iter()
                .find(|f| f.name == n)
                .expect("in the table")
        };
        assert!(by_name("v_max_xy").max <= 1.0);
        assert!(by_name("omega_max").max <= 4.0);
        assert_eq!(
            by_name("v_max_xy").max_rule,
            "must be at most 1.0 m/s (the Go1's lateral trot limit, DESIGN §5)"
        );
    }

    #[test]
    fn check_orders_finite_sign_then_envelope() {
        let mass = NUMERIC_PARAMS[0];
        assert_eq!(mass.check(f64::NAN), Err(FINITE_RULE));
        assert_eq!(mass.check(f64::INFINITY), Err(FINITE_RULE));
        assert_eq!(mass.check(-1.0), Err(Sign::Positive.rule()));
        assert_eq!(mass.check(0.5), Err(mass.min_rule));
        assert_eq!(mass.check(1e6), Err(mass.max_rule));
        assert_eq!(mass.check(mass.min), Ok(()));
        assert_eq!(mass.check(mass.max), Ok(()));
    }
}
