//! The fake server held to the real one's contract: its replies to the
//! wire schemas, its behaviour to the API's rules.

use super::*;
use crate::api::{FeedEvent, Reply, TelemetryFeed};
use crate::api::{ScenarioKind, ScenarioPatch, ScenarioRequest};
use crate::model::telemetry::ServerMessage;
use serde_json::Value;
use tandem_core::params::ParamsPatch;
use tandem_core::protocol::conformance::check;
use tandem_core::protocol::reply_schema_for;

/// The contract test on the dashboard's side: every reply
/// the fake gives holds strictly to the schema of the type the real
/// server writes, so a field only the fake sends (the old `loop.missed`
/// and `late_p99_us`) fails here.
#[test]
fn every_reply_holds_to_the_servers_schema() {
    let server = FakeServer::new();
    let requests = [
        (Request::GetState, reply_schema_for::<StateReply>()),
        (Request::GetParams, reply_schema_for::<Params>()),
        (
            Request::PatchParams(ParamsPatch {
                k1: Some(11.0),
                ..ParamsPatch::default()
            }),
            reply_schema_for::<Params>(),
        ),
        (
            Request::Control(ControlAction::Estop),
            reply_schema_for::<ControlReply>(),
        ),
        (Request::GetState, reply_schema_for::<StateReply>()),
        (
            Request::Control(ControlAction::Reset { estop: Some(1) }),
            reply_schema_for::<ControlReply>(),
        ),
        (
            Request::SimHand(crate::api::HandForce::default()),
            reply_schema_for::<SimReply>(),
        ),
        (
            Request::Scenario(ScenarioRequest {
                scenario: ScenarioKind::Arc,
                keys: ScenarioPatch::default(),
            }),
            reply_schema_for::<SimReply>(),
        ),
        (Request::GetTrial, reply_schema_for::<TrialLabels>()),
        (Request::ListRecordings, reply_schema_for::<RecordingList>()),
        (
            Request::PutTrial(TrialLabels {
                subject: "S1".into(),
                ..TrialLabels::default()
            }),
            reply_schema_for::<TrialLabels>(),
        ),
        (
            Request::PutShadow(true),
            reply_schema_for::<tandem_core::protocol::shadow::ShadowReply>(),
        ),
        (
            Request::GetPreflight,
            reply_schema_for::<tandem_core::protocol::preflight::PreflightReply>(),
        ),
    ];
    // The robot's pre-flight and its override, on a go1 fake after the
    // simulator's (which reports no run and holds nothing).
    let go1 = FakeServer::new();
    go1.set_go1(tandem_core::protocol::preflight::PreflightReport::of(vec![
        tandem_core::protocol::preflight::PreflightCheck {
            name: "loop".into(),
            value: "p99 400 µs".into(),
            limit: "≤ 250 µs".into(),
            ok: false,
            status: tandem_core::protocol::preflight::CheckStatus::Fail,
            hint: "a quieter machine".into(),
        },
    ]));
    let robot = [
        Request::GetPreflight,
        Request::OverridePreflight(tandem_core::protocol::preflight::OverrideBody {
            check: "loop".into(),
            reason: "a test".into(),
        }),
        Request::GetState,
    ];
    for request in robot {
        let body = go1
            .answer(&request)
            .unwrap_or_else(|e| panic!("{request:?}: {e}"));
        let value: Value = serde_json::from_str(&body).expect("json");
        let schema = match request {
            Request::GetState => reply_schema_for::<StateReply>(),
            _ => reply_schema_for::<tandem_core::protocol::preflight::PreflightReply>(),
        };
        check(&schema, &value).unwrap_or_else(|e| panic!("{request:?}: {e}\n{value}"));
    }
    for (request, schema) in requests {
        let body = match server.answer(&request) {
            Ok(body) => body,
            Err(e) => panic!("{request:?}: {e}"),
        };
        let value: Value = serde_json::from_str(&body).expect("json");
        check(&schema, &value).unwrap_or_else(|e| panic!("{request:?}: {e}\n{value}"));
        // The client reads it as its route's typed reply.
        let reply = Reply::decode(&request, body);
        assert!(
            !matches!(reply, Reply::Unreadable(_)),
            "{request:?}: {reply:?}"
        );
    }
    // A refusal carries the server's error body.
    let refused = invalid_body("k1", "must be finite and > 0");
    let value: Value = serde_json::from_str(&refused).expect("json");
    check(&reply_schema_for::<ErrorBody>(), &value).expect("the error body");
    // The feed's hello is the server's hello.
    let mut feed = FakeFeed::connected();
    let mut events = Vec::new();
    feed.poll(&mut events);
    let hello = events
        .iter()
        .find_map(|e| match e {
            FeedEvent::Message(m @ ServerMessage::Hello(_)) => Some(m.clone()),
            _ => None,
        })
        .expect("a hello");
    let value = serde_json::to_value(&hello).expect("json");
    check(&reply_schema_for::<ServerMessage>(), &value).expect("the hello");
}
