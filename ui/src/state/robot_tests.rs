//! The robot's panels against the fake go1 server: a pre-flight run
//! shown and holding Start, an override taking the hold away, shadow mode
//! entered, a refusal to leave it shown where the toggle is.

use tandem_core::protocol::preflight::{CheckStatus, PreflightCheck, PreflightReport};

use super::Dashboard;
use crate::api::fake::FakeServer;
use crate::api::{Api, Request};

fn ask_all(server: &FakeServer, s: &mut Dashboard) {
    let mut api = server.api();
    for request in std::mem::take(&mut s.outbox) {
        api.send(request);
    }
    let mut out = Vec::new();
    api.poll(&mut out);
    for response in out {
        s.on_response(response);
    }
}

fn go1_server() -> FakeServer {
    let server = FakeServer::new();
    let failed = PreflightCheck {
        name: "sensor_rate".into(),
        value: "4.0 Hz".into(),
        limit: "≥ 8 Hz".into(),
        ok: false,
        status: CheckStatus::Fail,
        hint: "the cup's firmware rate".into(),
    };
    server.set_go1(PreflightReport::of(vec![failed]));
    // These tests are about the pre-flight: its sign check has passed.
    server.pass_sign_check();
    server
}

#[test]
fn a_failed_check_holds_start_until_overridden_with_a_reason() {
    let server = go1_server();
    let mut s = Dashboard::new(1.0);
    s.outbox.push(Request::GetState);
    ask_all(&server, &mut s);
    assert!(s.is_robot());
    s.run_preflight();
    s.run_preflight();
    assert_eq!(s.outbox, [Request::GetPreflight], "one run at a time");
    ask_all(&server, &mut s);
    let hold = s.preflight.start_hold(false).expect("held");
    assert!(hold.contains("`sensor_rate`"), "{hold}");
    let rows = s.preflight.rows();
    assert_eq!(rows.len(), 1);
    assert!(rows[0].may_override);
    // The server refuses a Start meanwhile, as the panel says.
    s.outbox
        .push(Request::Control(crate::api::ControlAction::Start));
    ask_all(&server, &mut s);
    assert!(
        s.last_error
            .text
            .as_deref()
            .is_some_and(|e| e.contains("pre-flight"))
    );
    s.preflight
        .reasons
        .insert("sensor_rate".into(), "bench cup at 4 Hz".into());
    s.override_check("sensor_rate");
    ask_all(&server, &mut s);
    assert_eq!(s.preflight.start_hold(false), None, "{:?}", s.preflight);
    let rows = s.preflight.rows();
    assert_eq!(rows[0].overridden.as_deref(), Some("bench cup at 4 Hz"));
    assert!(!rows[0].may_override);
    assert!(s.preflight.reasons.is_empty(), "the reason went in");
}

#[test]
fn an_override_the_server_refuses_is_shown_in_the_panel() {
    let server = go1_server();
    let mut s = Dashboard::new(1.0);
    // No run yet: the server has nothing to override.
    s.preflight
        .reasons
        .insert("sensor_rate".into(), "bench".into());
    s.override_check("sensor_rate");
    ask_all(&server, &mut s);
    let e = s.preflight.error.clone().expect("refused");
    assert!(e.contains("override of `sensor_rate` refused"), "{e}");
}

#[test]
fn shadow_is_entered_and_a_refusal_to_leave_it_is_shown() {
    let server = go1_server();
    let mut s = Dashboard::new(1.0);
    s.outbox.push(Request::GetState);
    ask_all(&server, &mut s);
    assert_eq!(s.in_shadow(), Some(false));
    s.toggle_shadow();
    assert_eq!(s.outbox, [Request::PutShadow(true)]);
    ask_all(&server, &mut s);
    assert!(server.shadow());
    assert_eq!(s.outbox, [Request::GetState], "the state is read again");
    ask_all(&server, &mut s);
    assert_eq!(s.in_shadow(), Some(true));
    server.refuse_leaving_shadow(Some("the robot does not report standing still"));
    s.toggle_shadow();
    assert_eq!(s.outbox, [Request::PutShadow(false)]);
    ask_all(&server, &mut s);
    assert!(server.shadow(), "still in shadow");
    let why = s.shadow.refused.clone().expect("refused");
    assert!(
        why.contains("leaving shadow refused") && why.contains("standing still"),
        "{why}"
    );
    assert_eq!(s.shadow.asked, None, "the toggle is free again");
    // In shadow, Start is not held by the pre-flight.
    s.run_preflight();
    ask_all(&server, &mut s);
    assert!(s.preflight.start_hold(false).is_some(), "held when live");
    assert_eq!(s.preflight.start_hold(true), None);
}

#[test]
fn the_sign_check_is_followed_to_its_verdict_and_frees_the_start() {
    let server = FakeServer::new();
    server.set_go1(PreflightReport::of(Vec::new()));
    let mut s = Dashboard::new(1.0);
    s.outbox.push(Request::GetState);
    ask_all(&server, &mut s);
    s.run_preflight();
    ask_all(&server, &mut s);
    let hold = s
        .preflight
        .start_hold(false)
        .expect("the sign check holds it");
    assert!(hold.contains("sign check"), "{hold}");
    // Outside shadow mode the server refuses, and the panel says why.
    s.start_sign_check();
    ask_all(&server, &mut s);
    assert!(
        s.sign_check
            .error
            .as_deref()
            .is_some_and(|e| e.contains("shadow")),
        "{:?}",
        s.sign_check
    );
    s.outbox.push(Request::PutShadow(true));
    s.start_sign_check();
    ask_all(&server, &mut s);
    assert!(s.sign_check.running(), "{:?}", s.sign_check);
    let mut prompts = Vec::new();
    for k in 0..20 {
        s.now_s = f64::from(k);
        s.poll_sign_check();
        ask_all(&server, &mut s);
        prompts.extend(s.sign_check.prompt().map(str::to_owned));
        if !s.sign_check.running() {
            break;
        }
    }
    assert!(
        prompts
            .iter()
            .any(|p| p.starts_with("push the object forward")),
        "{prompts:?}"
    );
    assert_eq!(
        s.sign_check.status(),
        "passed: every sign and chamber as DESIGN says"
    );
    assert_eq!(
        s.preflight.start_hold(false),
        None,
        "the verdict's gate is taken"
    );
    s.poll_sign_check();
    assert!(s.outbox.is_empty(), "a finished check is not polled");
}
