//! Answers applied to the dashboard's pieces: a state read shown as its
//! lines, and a 2xx body that is not its route's reply standing in with
//! what was sent.

use tandem_core::params::ParamsPatch;
use tandem_core::protocol::trial::TrialLabels;

use super::Dashboard;
use crate::api::fake::FakeServer;
use crate::api::{Api, ControlAction, Reply, Request, Response};

/// `request` sent to `server`, and its answer applied to `s`.
fn ask(server: &FakeServer, s: &mut Dashboard, request: Request) {
    let mut api = server.api();
    api.send(request);
    let mut out = Vec::new();
    api.poll(&mut out);
    for response in out {
        s.on_response(response);
    }
}

#[test]
fn a_state_read_shows_its_lines() {
    let server = FakeServer::new();
    let mut s = Dashboard::new(1.0);
    ask(&server, &mut s, Request::Control(ControlAction::Start));
    assert_eq!(
        s.outbox,
        [Request::GetState],
        "a command reads the state again"
    );
    ask(&server, &mut s, Request::GetState);
    let state = &s.server;
    assert_eq!(state.backend.as_deref(), Some("sim"));
    assert_eq!(state.control.as_deref(), Some("running"));
    assert!(state.params.expect("params").bap);
    assert!(state.links.contains(&("robot".into(), "ok".into())));
    assert!(
        state.loop_stats.contains(&("ticks".into(), "1000".into())),
        "{:?}",
        state.loop_stats
    );
    assert!(
        state
            .loop_stats
            .contains(&("period".into(), "2000.0 µs".into()))
    );
    assert!(s.params_known, "the state's parameters are taken");
}

#[test]
fn an_unreadable_answer_stands_in_with_what_was_sent() {
    let mut s = Dashboard::new(1.0);
    let unreadable = |request| Response {
        request,
        outcome: Ok(Reply::Unreadable("expected value".into())),
    };
    let patch = ParamsPatch {
        k1: Some(12.5),
        ..ParamsPatch::default()
    };
    s.on_response(unreadable(Request::PatchParams(patch)));
    assert!((s.params.k1 - 12.5).abs() < 1e-12, "the patch as sent");
    let labels = TrialLabels {
        subject: "S1".into(),
        ..TrialLabels::default()
    };
    s.on_response(unreadable(Request::PutTrial(labels.clone())));
    assert_eq!(s.labels.server, Some(labels));
    assert_eq!(s.outbox, [Request::GetTrial], "the labels are read back");
    s.on_response(unreadable(Request::ListRecordings));
    assert_eq!(
        s.recordings.error.as_deref(),
        Some("the listing did not parse: expected value")
    );
    s.on_response(unreadable(Request::GetState));
    assert!(s.server.reply.is_none(), "nothing is guessed");
}
