//! The envelope of every parameter (DESIGN §8): each bound refused just
//! outside and accepted on it, `null` refused by name, the combined rules,
//! the bodies of the hostile tests, every preset the project ships, and the
//! property that any parameter set that validates keeps the controller's
//! command finite and within its limits for any physical input and dt.

use proptest::prelude::*;

use super::*;
use crate::admittance::{Controller, ControllerInput};

/// The longest dt a tick integrates over: the server caps a late tick at
/// `control.max_dt_ms`, which it refuses above 1000 ms.
const MAX_DT_S: f64 = 1.0;

/// A valid set far from the combined rules, so each field can sit on either
/// of its bounds: light, ζ ∈ [1, 10] (coast times of at most 10 s).
fn roomy() -> Params {
    Params {
        mass_xy: 1.0,
        inertia_theta: 0.1,
        zeta_low: 1.0,
        zeta_high: 10.0,
        ..Params::default()
    }
}

fn refusal(p: &Params, json: &str) -> ParamError {
    match p.patched_from_json(json) {
        Err(ParamsParseError::Invalid(e)) => e,
        other => panic!("{json}: expected a broken rule, got {other:?}"),
    }
}

#[test]
fn every_bound_is_refused_just_outside_and_accepted_on_it() {
    let base = roomy();
    assert_eq!(base.validate(), Ok(()));
    for f in NUMERIC_PARAMS {
        let below = f.min - 1e-6 * f.min.abs();
        let above = f.max + 1e-6 * f.max.abs();
        for (value, rule) in [(below, f.min_rule), (above, f.max_rule)] {
            let mut p = base;
            assert_eq!(
                p.apply(&f.patch(value)),
                Err(ParamError {
                    field: f.name,
                    rule
                }),
                "{} = {value}",
                f.name
            );
            assert_eq!(p, base, "{}: a refused patch changes nothing", f.name);
            let e = refusal(&base, &format!("{{\"{}\": {value:?}}}", f.name));
            assert_eq!((e.field, e.rule), (f.name, rule));
        }
        for bound in [f.min, f.max] {
            let mut p = base;
            if f.name == "zeta_high" {
                // ζ_high at its floor needs ζ_low there too (ζ_low ≤ ζ_high).
                p.zeta_low = p.zeta_low.min(bound);
            }
            let before = p;
            p.apply(&f.patch(bound))
                .unwrap_or_else(|e| panic!("{} = {bound}: {e}", f.name));
            assert_eq!(f.get(&p).to_bits(), bound.to_bits());
            assert_eq!(
                p.patched(&f.patch(f.get(&before))),
                before,
                "only {} changed",
                f.name
            );
        }
    }
}

#[test]
fn the_hostile_tests_bodies_are_refused_naming_the_field_and_the_bound() {
    let p = Params::default();
    let e = refusal(&p, r#"{"v_max_xy": 100, "omega_max": 100}"#);
    assert_eq!(e.field, "v_max_xy");
    assert_eq!(
        e.to_string(),
        "invalid parameter `v_max_xy`: must be at most 1.0 m/s (the Go1's lateral trot limit, DESIGN §5)"
    );
    let e = refusal(&p, r#"{"omega_max": 100}"#);
    assert_eq!(e.field, "omega_max");
    assert!(e.rule.starts_with("must be at most 4.0 rad/s"), "{e}");
    let e = refusal(
        &p,
        r#"{"zeta_low": 1e-200, "zeta_high": 1e-200, "damping_xy": 1e-200}"#,
    );
    assert_eq!(e.field, "damping_xy");
    assert!(e.rule.starts_with("must be at least 1.0 N·s/m"), "{e}");
    let e = refusal(&p, r#"{"zeta_low": 1e-200, "zeta_high": 1e-200}"#);
    assert_eq!(e.field, "zeta_low");
    assert!(e.rule.starts_with("must be at least 0.01 ("), "{e}");
    let e = refusal(&p, r#"{"f0": null}"#);
    assert_eq!((e.field, e.rule), ("f0", FINITE_RULE));
}

#[test]
fn null_is_refused_for_every_numeric_field_never_read_as_absent() {
    for f in NUMERIC_PARAMS {
        let json = format!("{{\"{}\": null}}", f.name);
        let patch: ParamsPatch = serde_json::from_str(&json).expect("well-formed");
        assert!(f.in_patch(&patch).is_some_and(f64::is_nan), "{json}");
        let mut p = Params::default();
        assert_eq!(
            p.apply(&patch),
            Err(ParamError {
                field: f.name,
                rule: FINITE_RULE
            })
        );
        assert_eq!(p, Params::default());
        // Next to a valid change it spoils the whole patch.
        let other = if f.name == "k2" { "k1" } else { "k2" };
        let json = format!("{{\"{other}\": 2.0, \"{}\": null}}", f.name);
        assert_eq!(refusal(&Params::default(), &json).field, f.name, "{json}");
    }
    // A key left out is absent; `null` for a flag is a JSON error naming it.
    let patch: ParamsPatch = serde_json::from_str(r#"{"k2": 2.0}"#).expect("valid");
    assert_eq!(
        (patch.f0, patch.bap, patch.damping_mode),
        (None, None, None)
    );
    for name in ["bap", "damping_mode"] {
        let json = format!("{{\"{name}\": null}}");
        match Params::default().patched_from_json(&json) {
            Err(ParamsParseError::Json(e)) => {
                let text = e.to_string();
                assert!(text.contains(&format!("`{name}`: null is not")), "{text}");
            }
            other => panic!("{json}: {other:?}"),
        }
    }
    assert!(serde_json::from_str::<ParamsPatch>(r#"{"f0": "20"}"#).is_err());
    // NaN goes out as null (serde_json) and comes back refused.
    let nan = serde_json::to_string(&NUMERIC_PARAMS[9].patch(f64::NAN)).expect("ser");
    assert_eq!(nan, r#"{"f0":null}"#);
}

#[test]
fn combined_rules_name_a_field_and_their_number() {
    let p = Params::default();
    let e = refusal(&p, r#"{"zeta_low": 2.0}"#);
    assert_eq!((e.field, e.rule), ("zeta_low", "must be ≤ zeta_high"));
    assert!(
        p.patched_from_json(r#"{"zeta_low": 1.0}"#).is_ok(),
        "equal is allowed"
    );
    // Coast time M/(ζ_low·D): 13/(0.1·20) = 6.5 s; ×10 on M is 65 s.
    let e = refusal(&p, r#"{"mass_xy": 130.0}"#);
    assert_eq!(e.field, "mass_xy");
    assert!(e.rule.contains("must be at most 60 s"), "{e}");
    assert!(
        p.patched_from_json(r#"{"mass_xy": 120.0}"#).is_ok(),
        "60 s exactly"
    );
    let e = refusal(&p, r#"{"zeta_low": 0.01}"#);
    assert_eq!(
        e.field, "mass_xy",
        "ζ_low at its floor with the paper's M and D"
    );
    // Yaw: 1.5/(0.1·5) = 3 s; d_θ = 0.2 makes it 75 s.
    let e = refusal(&p, r#"{"damping_theta": 0.2}"#);
    assert_eq!(e.field, "inertia_theta");
    assert!(e.rule.contains("must be at most 60 s"), "{e}");
    assert!(
        MAX_COAST_TIME_S.to_string() == "60",
        "the rules' text states the constant"
    );
}

/// The default set and every parameter set the project ships or documents
/// (examples/, docs/, the sim and e2e tests) keep their envelopes.
#[test]
fn defaults_and_every_shipped_preset_validate() {
    assert_eq!(Params::default().validate(), Ok(()));
    let presets = [
        // The paper's translation experiment, ζ ∈ [0.4, 1.5] (DESIGN §3;
        // examples/experiments, examples/paper_study.py, docs/simulation.md).
        r#"{"zeta_low": 0.4, "zeta_high": 1.5}"#,
        r#"{"zeta_low": 0.4, "zeta_high": 1.5, "damping_mode": "low"}"#,
        r#"{"zeta_low": 0.4, "zeta_high": 1.5, "damping_mode": "high"}"#,
        r#"{"bap": false}"#,
        // docs/experiments.md: an earlier barrier.
        r#"{"f0": 30.0}"#,
        // tests/e2e/replay.rs and tests/e2e/server/*.
        r#"{"zeta_low": 0.4, "zeta_high": 1.5, "k2": 2.0, "f_min": -30}"#,
        r#"{"k2": 4.0, "zeta_high": 1.5}"#,
        r#"{"zeta_low": 0.3, "bap": false, "damping_mode": "low"}"#,
        r#"{"zeta_low": 0.5}"#,
        r#"{"k2": 2.5, "bap": false}"#,
        // The dashboard's tests: a gain typed live.
        r#"{"k1": 12.5}"#,
        r#"{"k2": 9}"#,
    ];
    for json in presets {
        Params::default()
            .patched_from_json(json)
            .unwrap_or_else(|e| panic!("{json}: {e}"));
    }
}

/// A value inside `f`'s envelope: either bound, or log-uniform between them
/// (every envelope spans more than a decade, and one sign).
fn in_envelope(f: NumericParam) -> BoxedStrategy<f64> {
    let (a, b) = (f.min.abs(), f.max.abs());
    let sign = f.min.signum();
    let interior =
        (a.min(b).ln()..=a.max(b).ln()).prop_map(move |l| (sign * l.exp()).clamp(f.min, f.max));
    prop_oneof![1 => Just(f.min), 1 => Just(f.max), 8 => interior].boxed()
}

fn valid_params() -> impl Strategy<Value = Params> {
    let values: Vec<BoxedStrategy<f64>> = NUMERIC_PARAMS.iter().map(|f| in_envelope(*f)).collect();
    let mode = prop_oneof![
        Just(DampingMode::Variable),
        Just(DampingMode::Low),
        Just(DampingMode::High)
    ];
    (values, any::<bool>(), mode)
        .prop_map(|(values, bap, damping_mode)| {
            let mut p = Params {
                bap,
                damping_mode,
                ..Params::default()
            };
            for (f, v) in NUMERIC_PARAMS.iter().zip(values) {
                f.set(&mut p, v);
            }
            if p.zeta_low > p.zeta_high {
                std::mem::swap(&mut p.zeta_low, &mut p.zeta_high);
            }
            p
        })
        .prop_filter("the combined rules hold", |p| p.validate().is_ok())
}

/// Inputs a real tick can see: forces and torques well past what a person
/// and the MIGHTY produce (its chambers read about −487…+500 N), and any dt
/// the loop can integrate over, down to the smallest positive f64.
fn physical_input() -> impl Strategy<Value = ControllerInput> {
    let force = -2000.0f64..2000.0;
    let torque = -500.0f64..500.0;
    let chamber = proptest::array::uniform4(-500.0f64..500.0);
    let dt = prop_oneof![
        1 => Just(MAX_DT_S),
        1 => Just(f64::MIN_POSITIVE),
        8 => (-12.0f64..=0.0).prop_map(|e| MAX_DT_S * 10f64.powf(e)),
    ];
    (force.clone(), force, torque, chamber, dt).prop_map(|(fx, fy, tz, f, dt_s)| ControllerInput {
        u_h: [fx, fy, tz],
        f,
        dt_s,
    })
}

proptest! {
    #[test]
    fn any_valid_params_keep_the_command_finite_and_within_limits(
        p in valid_params(),
        inputs in proptest::collection::vec(physical_input(), 1..40),
    ) {
        let mut c = Controller::new(p).expect("validated");
        let lim = p.velocity_limits();
        for input in &inputs {
            let out = c.step(input);
            prop_assert!(!out.input_rejected);
            for j in 0..3 {
                prop_assert!(out.v[j].is_finite(), "v {:?} with {:?}, {:?}", out.v, p, input);
                prop_assert!(out.v[j].abs() <= lim[j], "v {:?} over {:?}", out.v, lim);
            }
            // ζ_low + (ζ_high − ζ_low)·1 may round one ulp past ζ_high.
            let ulps = 1e-15 * p.zeta_high;
            prop_assert!(out.zeta >= p.zeta_low && out.zeta <= p.zeta_high + ulps, "ζ {}", out.zeta);
            prop_assert!(out.f_v.is_finite() && out.f_v.abs() <= p.tau_v_max);
            prop_assert!(out.power_w.is_finite() && out.w.is_finite() && out.f_m.is_finite());
        }
    }

    #[test]
    fn any_value_outside_a_fields_envelope_is_refused_and_changes_nothing(
        i in 0..NUMERIC_PARAMS.len(),
        side in 0..4u8,
        scale in -6.0f64..6.0,
    ) {
        let f = NUMERIC_PARAMS[i];
        let span = f.max - f.min;
        let value = match side {
            0 => f.min - span * 10f64.powf(scale),
            1 => f.max + span * 10f64.powf(scale),
            2 => f64::NAN,
            _ => if scale > 0.0 { f64::INFINITY } else { f64::NEG_INFINITY },
        };
        let mut p = Params::default();
        let e = p.apply(&f.patch(value)).expect_err("outside the envelope");
        prop_assert_eq!(e.field, f.name);
        prop_assert_eq!(p, Params::default());
    }
}
