//! The nineteen numeric parameters of DESIGN §6 as one table: name, the
//! paper's symbol, unit, sign rule, envelope (lower and upper bound, both
//! inclusive, each with its physical reason) and accessors. Validation,
//! patching, the dashboard's editor and the tests all walk this table, so a
//! parameter and its bounds are added in one place (DESIGN §8, "Envelopes").
//!
//! Why every value needs an upper and a lower bound, not only a sign: the
//! exact ZOH step of DESIGN §3 step 5 divides by ζ·D and takes
//! exp(−ζ D dt / M); with ζ = D = 1e-200 their product underflows to 0 and
//! the command is 0/0 = NaN. With the floors below, ζ·D ≥ 0.01 · 0.1 =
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
    /// The lower bound as errors state it: number, unit and reason.
    pub min_rule: &'static str,
    /// The upper bound as errors state it: number, unit and reason.
    pub max_rule: &'static str,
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

/// The row of [`NUMERIC_PARAMS`] named `name` (a DESIGN §6 name).
#[must_use]
pub fn numeric_param(name: &str) -> Option<&'static NumericParam> {
    NUMERIC_PARAMS.iter().find(|p| p.name == name)
}

/// A bound's rule text: "must be at least 1.0 kg (why)", no unit for a pure
/// number. The unit comes as a token tree so `""` can be matched.
macro_rules! bound_rule {
    ($word:literal, $bound:literal, "", $why:literal) => {
        concat!("must be ", $word, " ", stringify!($bound), " (", $why, ")")
    };
    ($word:literal, $bound:literal, $unit:tt, $why:literal) => {
        concat!(
            "must be ",
            $word,
            " ",
            stringify!($bound),
            " ",
            $unit,
            " (",
            $why,
            ")"
        )
    };
}

macro_rules! numeric_params {
    ($(
        $name:ident : $symbol:literal, $unit:tt, $sign:ident,
        min $min:literal: $min_why:literal,
        max $max:literal: $max_why:literal;
    )*) => {
        /// Every numeric parameter of DESIGN §6, in its order, with its
        /// envelope.
        pub const NUMERIC_PARAMS: &[NumericParam] = &[$(
            NumericParam {
                name: stringify!($name),
                symbol: $symbol,
                unit: $unit,
                sign: Sign::$sign,
                min: $min,
                max: $max,
                min_rule: bound_rule!("at least", $min, $unit, $min_why),
                max_rule: bound_rule!("at most", $max, $unit, $max_why),
                get: |p| p.$name,
                set: |p, v| p.$name = v,
                in_patch: |patch| patch.$name,
                put: |patch, v| patch.$name = Some(v),
            },
        )*];
    };
}

// The reasons: DESIGN §4 gives the MIGHTY's c = 0.4172 N per pressure unit
// and its ±5-unit dead-zone (≈ ±2 N); the stop ramp decelerates at 2 m/s²
// and 7.04 rad/s² (`StopRamp`); a person leads with tens of newtons through
// a ~0.6 m lever (DESIGN §7). Each range holds the paper's §V value and the
// translation experiment's ζ ∈ [0.4, 1.5] with a wide margin.
numeric_params! {
    mass_xy: "M_d", "kg", Positive,
        min 1.0: "lighter, one 2 N sensor step (the MIGHTY's dead-zone, DESIGN §4) asks for more than the 2 m/s² of the stop ramp",
        max 200.0: "heavier, a person's 100 N accelerates it at under 0.5 m/s²: it cannot be led";
    inertia_theta: "m_θ", "kg·m²", Positive,
        min 0.1: "lighter, a 1 N·m step asks for more than the 7 rad/s² of the stop ramp",
        max 20.0: "heavier, a person's 20 N·m turns it at under 1 rad/s²";
    damping_xy: "D_1", "N·s/m", Positive,
        min 1.0: "less, a 1 N push at ζ = 1 asks for 1 m/s: sensor noise would walk the robot; with ζ ≥ 0.01 the ZOH divisor ζ·D stays ≥ 0.01, DESIGN §3 step 5",
        max 1000.0: "more, at ζ = 1 a person needs over 100 N for 0.1 m/s";
    damping_theta: "d_θ", "N·m·s/rad", Positive,
        min 0.1: "less, a 0.1 N·m moment at ζ = 1 asks for 1 rad/s; with ζ ≥ 0.01 the ZOH divisor ζ·d_θ stays ≥ 0.001, DESIGN §3 step 5",
        max 200.0: "more, at ζ = 1 a person needs over 20 N·m for 0.1 rad/s";
    zeta_low: "ζ_low", "", Positive,
        min 0.01: "ζ·D divides the ZOH step, DESIGN §3 step 5: below, the damping all but vanishes",
        max 10.0: "ten times the base damping D: raise D instead";
    zeta_high: "ζ_high", "", Positive,
        min 0.01: "ζ·D divides the ZOH step, DESIGN §3 step 5: below, the damping all but vanishes",
        max 10.0: "ten times the base damping D: raise D instead";
    lambda: "λ", "1/W", Positive,
        min 0.01: "smaller, ζ falls by 1/e only at 100 W of leading power: use damping_mode \"high\"",
        max 100.0: "larger, ζ falls by 1/e at 0.01 W, within sensor noise: use damping_mode \"low\"";
    k1: "k1", "", Positive,
        min 0.01: "a thousandth of the paper's 10; bap = false turns the barrier off",
        max 1000.0: "a hundred times the paper's 10; with f0 ≥ 2 N, ∂W/∂f_m stays finite at the 1e-3·f0 floor, DESIGN §3 step 3";
    k2: "k2", "", Positive,
        min 0.01: "a hundredth of the paper's 1; bap = false turns the barrier off",
        max 100.0: "a hundred times the paper's 1: beyond, the barrier sits at its τ_v,max clamp as soon as it acts";
    f0: "f0", "N", Positive,
        min 2.0: "a region of effect narrower than the MIGHTY's ±2 N dead-zone cannot be sensed, DESIGN §4",
        max 450.0: "wider than the deepest allowed f_min, the barrier would act on a cup at rest";
    beta: "β", "m", Positive,
        min 0.001: "shorter, the barrier's yaw sensitivity βκ vanishes",
        max 0.2: "the chambers sit 14 mm off the cup's centre, DESIGN §4, the paper uses 40 mm: 0.2 m is off any suction cup";
    kappa: "κ", "N/m", Positive,
        min 0.1: "softer, the barrier's yaw sensitivity βκ vanishes",
        max 10000.0: "stiffer than the cup's rubber lip can be";
    f_min: "f_min", "N", Negative,
        min -450.0: "the MIGHTY reads no tension below c·b ≈ −487 N at p_i = 0, DESIGN §4: a lower threshold could never be seen",
        max -5.0: "a cup at rest reads within the ±2 N dead-zone, h(0) = −ln 4: a higher threshold would flag a resting cup";
    tau_v_max: "τ_v,max", "N·m", Positive,
        min 0.1: "a smaller clamp cannot turn the robot; bap = false turns the barrier off",
        max 100.0: "a person's 100 N on the 0.6 m lever is 60 N·m: a larger barrier torque would overpower any person";
    v_max_xy: "v_max", "m/s", Positive,
        min 0.01: "slower, the robot cannot be led; stop halts it",
        max 1.0: "the Go1's lateral trot limit, DESIGN §5";
    omega_max: "ω_max", "rad/s", Positive,
        min 0.01: "slower, the robot cannot be turned; stop halts it",
        max 4.0: "the Go1's yaw trot limit, DESIGN §5";
    s_hat: "ŝ", "N/rad", Positive,
        min 1.0: "less, the person's yaw-rate estimate (Δδ)/(ŝ·T) of the predictive BAP divides by almost nothing",
        max 100000.0: "a chamber moving 100 kN per radian would tear the seal at a 0.05° wobble";
    b_hat: "b̂", "N·s/rad", Positive,
        min 0.01: "less is no yaw-rate term at all (the predictor's b̂·Δω)",
        max 10000.0: "a chamber moving 10 kN per rad/s would tear the seal at 0.01 rad/s";
    tau_hat: "τ̂", "s", Positive,
        min 0.002: "shorter than one 2 ms tick the lag model ω_ℓ += (v_z − ω_ℓ)·dt/τ̂ overshoots",
        max 2.0: "a robot that lags its command by seconds cannot be led";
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
