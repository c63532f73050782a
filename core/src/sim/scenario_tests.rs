use super::*;

#[test]
fn defaults_are_valid_for_both_kinds() {
    for kind in [ScenarioKind::Translate, ScenarioKind::Arc] {
        let s = Scenario::new(kind);
        assert_eq!(s.validate(), Ok(()));
        assert_eq!(s.kind, kind);
        assert_eq!(kind.as_str().parse::<ScenarioKind>(), Ok(kind));
    }
    assert_eq!(
        "circle".parse::<ScenarioKind>().map_err(|e| e.field),
        Err("scenario")
    );
}

#[test]
fn every_design_key_is_accepted_and_laid() {
    let json = r#"{"distance_m": 2, "angle_deg": -45, "move_time_s": 4,
        "duration_s": 9, "person_stiffness_n_per_m": 300,
        "person_damping_ns_per_m": 30, "lever_m": 0.8, "robot_lag_s": 0.2,
        "sensor_hz": 50}"#;
    let s = Scenario::new(ScenarioKind::Arc)
        .patched_from_json(json)
        .expect("valid");
    assert_eq!(
        [
            s.distance_m,
            s.angle_deg,
            s.move_time_s,
            s.duration_s,
            s.person_stiffness_n_per_m,
            s.person_damping_ns_per_m,
            s.lever_m,
            s.robot_lag_s,
            s.sensor_hz
        ],
        [2.0, -45.0, 4.0, 9.0, 300.0, 30.0, 0.8, 0.2, 50.0]
    );
    assert_eq!(
        s.kind,
        ScenarioKind::Arc,
        "the file does not change the kind"
    );
    assert_eq!(
        s.start_delay_s,
        Scenario::new(ScenarioKind::Arc).start_delay_s
    );
}

#[test]
fn unknown_keys_and_wrong_types_are_json_errors_naming_the_key() {
    let base = Scenario::default();
    let e = base.patched_from_json(r#"{"speed": 3}"#).unwrap_err();
    assert!(matches!(e, ScenarioParseError::Json(_)));
    assert!(e.to_string().contains("speed"), "{e}");
    let e = base
        .patched_from_json(r#"{"sensor_hz": "fast"}"#)
        .unwrap_err();
    assert!(matches!(e, ScenarioParseError::Json(_)), "{e}");
    assert!(base.patched_from_json("[1, 2]").is_err());
}

#[test]
fn each_rule_names_its_field() {
    let base = Scenario::default();
    let cases = [
        (r#"{"move_time_s": 0}"#, "move_time_s"),
        (r#"{"duration_s": -1}"#, "duration_s"),
        (r#"{"duration_s": 4000}"#, "duration_s"),
        (r#"{"sensor_hz": 0}"#, "sensor_hz"),
        (r#"{"sensor_hz": 1e300}"#, "sensor_hz"),
        (
            r#"{"person_stiffness_n_per_m": 0}"#,
            "person_stiffness_n_per_m",
        ),
        (
            r#"{"person_damping_ns_per_m": -1}"#,
            "person_damping_ns_per_m",
        ),
        (r#"{"lever_m": 0}"#, "lever_m"),
        (r#"{"robot_lag_s": -0.1}"#, "robot_lag_s"),
        (r#"{"detach_force_n": 5}"#, "detach_force_n"),
        (r#"{"start_delay_s": -1}"#, "start_delay_s"),
        (
            r#"{"robot_accel_max_m_per_s2": 0}"#,
            "robot_accel_max_m_per_s2",
        ),
        (
            r#"{"person_model": "damped_end", "person_damping_ns_per_m": 0}"#,
            "person_damping_ns_per_m",
        ),
        (
            r#"{"cup_yaw_stiffness_n_per_rad": 0}"#,
            "cup_yaw_stiffness_n_per_rad",
        ),
        (r#"{"sensor_noise_n": -1}"#, "sensor_noise_n"),
        (
            r#"{"sensor_hz": 500, "sensor_latency_s": 0.07}"#,
            "sensor_latency_s",
        ),
    ];
    for (json, field) in cases {
        match base.patched_from_json(json) {
            Err(ScenarioParseError::Invalid(e)) => {
                assert_eq!(e.field, field, "{json}");
                assert!(e.to_string().contains(field));
            }
            other => panic!("{json}: expected a rule violation, got {other:?}"),
        }
    }
    let nan = base.patched(&ScenarioPatch {
        distance_m: Some(f64::NAN),
        ..ScenarioPatch::default()
    });
    assert_eq!(nan.validate().map_err(|e| e.field), Err("distance_m"));
    // Zero lag and zero damping are allowed.
    assert!(
        base.patched_from_json(r#"{"robot_lag_s": 0, "person_damping_ns_per_m": 0}"#)
            .is_ok()
    );
}
