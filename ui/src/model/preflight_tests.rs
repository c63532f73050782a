//! The pre-flight panel's model: rows, overrides, the Start hold.

use tandem_core::protocol::preflight::{CheckStatus, PreflightCheck, PreflightReport};

use super::*;

fn check(name: &str, status: CheckStatus) -> PreflightCheck {
    PreflightCheck {
        name: name.into(),
        value: "12 Hz".into(),
        limit: "≥ 8 Hz".into(),
        ok: status == CheckStatus::Pass,
        status,
        hint: if status == CheckStatus::Pass {
            String::new()
        } else {
            "check the cable".into()
        },
    }
}

fn held() -> PreflightReply {
    PreflightReply {
        required: true,
        start_allowed: false,
        report: Some(PreflightReport::of(vec![
            check("robot_link", CheckStatus::Pass),
            check("sensor_rate", CheckStatus::Fail),
            check("sensor_bias", CheckStatus::Skipped),
        ])),
        overrides: vec![OverrideBody {
            check: "sensor_bias".into(),
            reason: "bench".into(),
        }],
        held: None,
        // A sign check passed: these tests are about the pre-flight's rows.
        sign_check: Some(PreflightReport::of(Vec::new())),
    }
}

#[test]
fn rows_say_which_checks_may_be_overridden_and_which_are() {
    let mut p = Preflight::default();
    assert!(p.run());
    assert!(!p.run(), "one run at a time");
    p.answered(held());
    assert!(!p.running);
    let rows = p.rows();
    let names: Vec<(&str, bool, bool)> = rows
        .iter()
        .map(|r| {
            (
                r.check.name.as_str(),
                r.may_override,
                r.overridden.is_some(),
            )
        })
        .collect();
    assert_eq!(
        names,
        [
            ("robot_link", false, false),
            ("sensor_rate", true, false),
            ("sensor_bias", false, true)
        ]
    );
    let hold = p.start_hold(false).expect("held");
    assert!(
        hold.contains("`sensor_rate`") && !hold.contains("sensor_bias"),
        "{hold}"
    );
    assert_eq!(p.start_hold(true), None, "shadow is never held");
}

#[test]
fn an_override_needs_a_reason_the_server_would_take() {
    let mut p = Preflight::default();
    p.answered(held());
    assert!(p.override_body("sensor_rate").is_err(), "no reason");
    assert!(p.error.as_deref().is_some_and(|e| e.contains("say why")));
    p.reasons.insert("sensor_rate".into(), "x".repeat(201));
    assert!(p.override_body("sensor_rate").is_err(), "too long");
    p.reasons.insert("sensor_rate".into(), "two\nlines".into());
    assert!(p.override_body("sensor_rate").is_err(), "a newline");
    p.reasons.insert(
        "sensor_rate".into(),
        "  the cup runs at 12 Hz on the bench  ".into(),
    );
    assert_eq!(
        p.override_body("sensor_rate"),
        Ok(OverrideBody {
            check: "sensor_rate".into(),
            reason: "the cup runs at 12 Hz on the bench".into(),
        })
    );
    assert_eq!(p.error, None);
}

#[test]
fn a_passed_or_unknown_gate_holds_nothing() {
    let mut p = Preflight::default();
    assert_eq!(p.start_hold(false), None, "nothing known yet");
    p.answered(PreflightReply {
        start_allowed: true,
        ..held()
    });
    assert_eq!(p.start_hold(false), None);
    p.answered(PreflightReply {
        required: false,
        report: None,
        ..held()
    });
    assert_eq!(p.start_hold(false), None, "the simulator");
    p.failed("HTTP 503".into());
    assert_eq!(p.error.as_deref(), Some("HTTP 503"));
}

#[test]
fn the_sign_checks_rows_and_its_waiver_join_the_table_and_the_gate_follows_it() {
    let mut p = Preflight::default();
    p.answered(PreflightReply {
        start_allowed: false,
        held: Some("no sign check has passed in this server's life".into()),
        report: Some(PreflightReport::of(vec![check(
            "robot_link",
            CheckStatus::Pass,
        )])),
        sign_check: Some(PreflightReport::of(vec![
            check("sign_rest", CheckStatus::Pass),
            check("sign_chambers", CheckStatus::Fail),
        ])),
        overrides: Vec::new(),
        ..held()
    });
    let open: Vec<String> = p
        .rows()
        .into_iter()
        .filter(|r| r.may_override)
        .map(|r| r.check.name)
        .collect();
    assert_eq!(open, ["sign_chambers", WHOLE_SIGN_CHECK]);
    let hold = p.start_hold(false).expect("held");
    assert!(hold.contains("no sign check has passed"), "{hold}");
    // A sign check's answer after it carries the newer gate.
    p.gate_changed(true, None);
    assert_eq!(p.start_hold(false), None);
    p.gate_changed(false, Some("the sign check `sign_chambers` failed".into()));
    assert!(
        p.start_hold(false)
            .expect("held")
            .contains("`sign_chambers`")
    );
    assert_eq!(p.start_hold(true), None, "shadow is never held");
}
