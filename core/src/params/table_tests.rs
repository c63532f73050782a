//! The parameter table and everything made from it agree: every row is in
//! [`PARAM_NAMES`], in the JSON of [`Params`] and in both schemas, in
//! exactly one of [`NUMERIC_PARAMS`] and [`CHOICE_PARAMS`], and round-trips
//! through a patch; and [`ParamsPatch`] reads JSON with the wire rules
//! (absent is `None`, a number's `null` is NaN, a choice's `null` and an
//! unknown or repeated key are serde errors naming the key).

use super::*;
use crate::protocol::{reply_schema_for, schema_for};

/// The table in DESIGN §6 order: the names of the paper's 18, then the
/// predictive BAP's mode and its three estimates.
#[test]
fn the_names_are_in_design_order() {
    assert_eq!(
        PARAM_NAMES,
        [
            "mass_xy",
            "inertia_theta",
            "damping_xy",
            "damping_theta",
            "zeta_low",
            "zeta_high",
            "lambda",
            "k1",
            "k2",
            "f0",
            "beta",
            "kappa",
            "f_min",
            "tau_v_max",
            "v_max_xy",
            "omega_max",
            "bap",
            "damping_mode",
            "bap_mode",
            "s_hat",
            "b_hat",
            "tau_hat",
        ]
    );
    // A name is an identifier, so unique; each is a row of one kind.
    for name in PARAM_NAMES {
        let kinds =
            usize::from(numeric_param(name).is_some()) + usize::from(choice_param(name).is_some());
        assert_eq!(kinds, 1, "{name}");
    }
    assert_eq!(
        NUMERIC_PARAMS.len() + CHOICE_PARAMS.len(),
        PARAM_NAMES.len()
    );
}

/// The JSON of a full set, of a full patch, and the properties of every
/// schema are the table's names, in its order where JSON keeps one.
#[test]
fn every_row_is_a_json_key_and_a_schema_property() {
    let full = ParamsPatch {
        bap: Some(false),
        damping_mode: Some(DampingMode::Low),
        bap_mode: Some(BapMode::Adaptive),
        ..NUMERIC_PARAMS
            .iter()
            .fold(ParamsPatch::default(), |mut patch, f| {
                (f.put)(&mut patch, f.min);
                patch
            })
    };
    let text = serde_json::to_string(&full).expect("ser");
    let order: Vec<usize> = PARAM_NAMES
        .iter()
        .map(|n| text.find(&format!("\"{n}\":")).expect(n))
        .collect();
    assert!(order.is_sorted(), "{text}");
    let defaults = serde_json::to_value(Params::default()).expect("ser");
    for schema in [
        schema_for::<Params>(),
        reply_schema_for::<Params>(),
        schema_for::<ParamsPatch>(),
        reply_schema_for::<ParamsPatch>(),
    ] {
        assert_eq!(schema["additionalProperties"], false);
        let properties = schema["properties"].as_object().expect("properties");
        assert_eq!(properties.len(), PARAM_NAMES.len());
        for name in PARAM_NAMES {
            let p = properties.get(name).unwrap_or_else(|| panic!("{name}"));
            // The row's doc comment is the property's description.
            assert!(
                p["description"].as_str().is_some_and(|d| d.len() > 10),
                "{name}: {p}"
            );
            assert!(defaults.get(name).is_some(), "{name}");
        }
    }
    // Params' schema gives each default; a patch's requires nothing.
    let schema = schema_for::<Params>();
    for name in PARAM_NAMES {
        assert_eq!(schema["properties"][name]["default"], defaults[name]);
    }
    assert!(schema_for::<ParamsPatch>().get("required").is_none());
}

/// Each row's patch sets its own field and only it, survives JSON, and a
/// patch holding every row's value gives exactly those values.
#[test]
fn every_row_round_trips_through_a_patch() {
    let base = Params::default();
    for f in NUMERIC_PARAMS {
        let patch = f.patch(f.max);
        let back: ParamsPatch =
            serde_json::from_str(&serde_json::to_string(&patch).expect("ser")).expect("de");
        assert_eq!(back, patch, "{}", f.name);
        let p = base.patched(&back);
        assert_eq!(f.get(&p).to_bits(), f.max.to_bits(), "{}", f.name);
        assert_eq!(p.patched(&f.patch(f.get(&base))), base, "{}", f.name);
    }
    for c in CHOICE_PARAMS {
        assert!(c.labels.len() >= 2, "{}", c.name);
        for (i, label) in c.labels.iter().enumerate() {
            let patch = c.patch(i);
            let json = serde_json::to_value(patch).expect("ser");
            let only = json.as_object().expect("object");
            assert_eq!(only.len(), 1, "{}: {json}", c.name);
            // The label is the value's JSON, as text.
            let wire = &only[c.name];
            let text = wire
                .as_str()
                .map_or_else(|| wire.to_string(), str::to_owned);
            assert_eq!(text, *label, "{}", c.name);
            let back: ParamsPatch = serde_json::from_value(json).expect("de");
            assert_eq!(c.in_patch(&back), Some(i), "{}", c.name);
            let p = base.patched(&back);
            assert_eq!((c.index(&p), c.label(&p)), (i, *label), "{}", c.name);
            assert_eq!(p.patched(&c.patch(c.index(&base))), base, "{}", c.name);
        }
        assert_eq!(c.patch(c.labels.len()), ParamsPatch::default());
        assert_eq!(c.in_patch(&ParamsPatch::default()), None);
    }
    assert_eq!(
        choice_param("damping_mode").map(|c| c.label(&base)),
        Some("variable")
    );
}

#[test]
fn absent_keys_are_none_and_a_sequence_fills_in_table_order() {
    let empty: ParamsPatch = serde_json::from_str("{}").expect("de");
    assert_eq!(empty, ParamsPatch::default());
    assert_eq!(Params::default().patched(&empty), Params::default());
    let short: ParamsPatch = serde_json::from_str("[13.5, 1.25]").expect("de");
    assert_eq!(
        short,
        ParamsPatch {
            mass_xy: Some(13.5),
            inertia_theta: Some(1.25),
            ..ParamsPatch::default()
        }
    );
}

/// The errors' words, as serde's derive gave them and the server's 400
/// bodies and the Python bindings pass on.
#[test]
fn malformed_patches_are_refused_naming_the_key() {
    let refusal = |json: &str| {
        serde_json::from_str::<ParamsPatch>(json)
            .expect_err(json)
            .to_string()
    };
    assert_eq!(
        refusal(r#"{"bap": null}"#),
        "`bap`: null is not a boolean (send true or false, or leave the key out) at line 1 column 13"
    );
    assert_eq!(
        refusal(r#"{"damping_mode": null}"#),
        "`damping_mode`: null is not one of \"variable\", \"low\", \"high\" (leave the key out to keep it) at line 1 column 22"
    );
    assert_eq!(
        refusal(r#"{"bap_mode": null}"#),
        "`bap_mode`: null is not one of \"paper\", \"predictive\", \"adaptive\" (leave the key out to keep it) at line 1 column 18"
    );
    assert_eq!(
        refusal(r#"{"k1": 1, "k1": 2}"#),
        "duplicate field `k1` at line 1 column 14"
    );
    assert_eq!(
        refusal(r#"{"k2": "NaN"}"#),
        "invalid type: string \"NaN\", expected f64 at line 1 column 12"
    );
    let unknown = refusal(r#"{"mass": 3}"#);
    let listed: Vec<String> = PARAM_NAMES.iter().map(|n| format!("`{n}`")).collect();
    assert_eq!(
        unknown,
        format!(
            "unknown field `mass`, expected one of {} at line 1 column 7",
            listed.join(", ")
        )
    );
    // Every choice's null is refused by name, even after a valid key.
    for c in CHOICE_PARAMS {
        let text = refusal(&format!("{{\"k2\": 2.0, \"{}\": null}}", c.name));
        assert!(
            text.starts_with(&format!("`{}`: null is not", c.name)),
            "{text}"
        );
    }
}

/// The value types' lists agree with their own serde names, and each
/// `null` rule names every value it lists.
#[test]
fn choice_values_list_their_wire_names() {
    fn check<T: ChoiceValue + serde::Serialize + std::fmt::Debug>() {
        assert_eq!(T::ALL.len(), T::LABELS.len());
        for (v, label) in T::ALL.iter().zip(T::LABELS) {
            let wire = serde_json::to_value(v).expect("ser");
            let text = wire
                .as_str()
                .map_or_else(|| wire.to_string(), str::to_owned);
            assert_eq!(text, *label, "{v:?}");
            assert!(T::NULL_RULE.contains(label), "{}: {label}", T::NULL_RULE);
        }
    }
    check::<bool>();
    check::<DampingMode>();
    check::<BapMode>();
    assert_eq!(DampingMode::ALL.len(), 3);
    assert_eq!(BapMode::ALL.len(), 3);
}
