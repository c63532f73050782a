//! Unit tests of the parameter set: defaults, rules, patches, names.

use super::*;

#[test]
fn defaults_are_the_papers_and_valid() {
    let p = Params::default();
    assert_eq!(p.validate(), Ok(()));
    assert_eq!(p.inertia(), [13.0, 13.0, 1.5]);
    assert_eq!(p.damping(), [20.0, 20.0, 5.0]);
    assert_eq!(p.velocity_limits(), [1.0, 1.0, 3.52]);
}

#[test]
fn each_numeric_field_rejects_a_wrong_sign_and_nan() {
    for f in NUMERIC_PARAMS {
        let bads: &[&str] = match f.sign {
            Sign::Positive => &["0", "-1", "1e400"],
            Sign::Negative => &["0", "5", "1e400"],
        };
        for bad in bads {
            let json = format!("{{\"{}\": {bad}}}", f.name);
            match Params::default().patched_from_json(&json) {
                Err(ParamsParseError::Invalid(e)) => {
                    assert_eq!((e.field, e.rule), (f.name, f.sign.rule()), "{json}");
                }
                // 1e400 is not representable: serde refuses it as JSON.
                Err(ParamsParseError::Json(_)) if *bad == "1e400" => {}
                other => panic!("{json}: expected a rule violation, got {other:?}"),
            }
        }
        let mut p = Params::default();
        assert_eq!(
            p.apply(&f.patch(f64::NAN)).map_err(|e| e.field),
            Err(f.name)
        );
        assert_eq!(p, Params::default(), "a refused patch changes nothing");
    }
}

#[test]
fn zeta_order_and_f_min_sign() {
    let p = Params::default();
    let e = p.patched_from_json(r#"{"zeta_low": 2.0}"#).unwrap_err();
    assert!(matches!(
        e,
        ParamsParseError::Invalid(ParamError {
            field: "zeta_low",
            ..
        })
    ));
    assert!(
        p.patched_from_json(r#"{"zeta_low": 1.0}"#).is_ok(),
        "equal is allowed"
    );
    for bad in ["0", "5"] {
        let e = p
            .patched_from_json(&format!("{{\"f_min\": {bad}}}"))
            .unwrap_err();
        assert!(matches!(
            e,
            ParamsParseError::Invalid(ParamError { field: "f_min", .. })
        ));
    }
}

#[test]
fn unknown_field_and_wrong_type_are_json_errors_naming_the_field() {
    let p = Params::default();
    let e = p.patched_from_json(r#"{"mass": 3}"#).unwrap_err();
    assert!(matches!(e, ParamsParseError::Json(_)));
    assert!(e.to_string().contains("mass"), "{e}");
    let e = p.patched_from_json(r#"{"bap": "yes"}"#).unwrap_err();
    assert!(matches!(e, ParamsParseError::Json(_)), "{e}");
    let e = p
        .patched_from_json(r#"{"damping_mode": "medium"}"#)
        .unwrap_err();
    assert!(e.to_string().contains("medium"), "{e}");
    assert!(p.patched_from_json("not json").is_err());
}

#[test]
fn patch_lays_only_given_fields() {
    let p = Params::default()
        .patched_from_json(r#"{"k2": 3.5, "bap": false, "damping_mode": "high"}"#)
        .expect("valid");
    assert!((p.k2 - 3.5).abs() < f64::EPSILON);
    assert!(!p.bap);
    assert_eq!(p.damping_mode, DampingMode::High);
    assert!((p.k1 - 10.0).abs() < f64::EPSILON);
}

#[test]
fn param_names_are_the_json_keys() {
    let v = serde_json::to_value(Params::default()).expect("ser");
    let mut keys: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect();
    let mut names = PARAM_NAMES.to_vec();
    keys.sort_unstable();
    names.sort_unstable();
    assert_eq!(keys, names);
}

#[test]
fn damping_mode_names_roundtrip() {
    for m in [DampingMode::Variable, DampingMode::Low, DampingMode::High] {
        assert_eq!(m.as_str().parse::<DampingMode>(), Ok(m));
        assert_eq!(
            serde_json::to_string(&m).expect("ser"),
            format!("\"{}\"", m.as_str())
        );
    }
    assert_eq!(
        "Variable".parse::<DampingMode>().map_err(|e| e.field),
        Err("damping_mode")
    );
}
