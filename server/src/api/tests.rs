//! Handler tests through `router(state)` with `tower::ServiceExt::oneshot`,
//! against a real control thread (sim backend, no real-time).

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use serde_json::{Value, json};
use tower::ServiceExt;

use super::*;
use crate::{Server, ServerConfig};

const TOKEN: &str = "test-token-123";

fn config() -> ServerConfig {
    let mut c = ServerConfig::default();
    c.control.realtime_priority = 0;
    c.control.lock_memory = false;
    // Router tests record nothing (the recorder has its own tests).
    c.recordings_dir = None;
    c
}

fn start() -> (Server, Router) {
    let server = Server::start(&config(), TOKEN.to_owned()).expect("start");
    let app = router(server.state());
    (server, app)
}

async fn call(
    app: &Router,
    method: &str,
    uri: &str,
    token: Option<&str>,
    body: Option<Value>,
) -> (StatusCode, Value) {
    let mut req = Request::builder().method(method).uri(uri);
    if let Some(t) = token {
        req = req.header("authorization", format!("Bearer {t}"));
    }
    if body.is_some() {
        req = req.header("content-type", "application/json");
    }
    let body = body.map_or_else(Body::empty, |b| Body::from(b.to_string()));
    let resp = app
        .clone()
        .oneshot(req.body(body).expect("request"))
        .await
        .expect("infallible");
    let status = resp.status();
    let bytes = resp.into_body().collect().await.expect("body").to_bytes();
    let value = serde_json::from_slice(&bytes).unwrap_or(Value::Null);
    (status, value)
}

#[tokio::test]
async fn token_required_everywhere_but_health() {
    let (server, app) = start();
    assert_eq!(
        call(&app, "GET", "/api/health", None, None).await.0,
        StatusCode::OK
    );
    for (method, path) in ROUTES.iter().filter(|(_, p)| *p != "/api/health") {
        let (status, body) = call(&app, method.as_str(), path, None, None).await;
        assert_eq!(status, StatusCode::UNAUTHORIZED, "{method} {path}");
        assert!(body["error"].as_str().is_some_and(|e| e.contains("token")));
        let (status, _) = call(&app, method.as_str(), path, Some("wrong-token-000"), None).await;
        assert_eq!(status, StatusCode::UNAUTHORIZED, "{method} {path}");
    }
    let (status, _) = call(
        &app,
        "GET",
        &format!("/api/state?token={TOKEN}"),
        None,
        None,
    )
    .await;
    assert_eq!(status, StatusCode::OK, "query token");
    // A bad token changes nothing.
    let (status, _) = call(
        &app,
        "PATCH",
        "/api/params",
        Some("nope-nope-nope"),
        Some(json!({"bap": false})),
    )
    .await;
    assert_eq!(status, StatusCode::UNAUTHORIZED);
    let (_, params) = call(&app, "GET", "/api/params", Some(TOKEN), None).await;
    assert_eq!(params["bap"], true);
    server.stop().await;
}

#[tokio::test]
async fn patch_round_trip_and_refusals_change_nothing() {
    let (server, app) = start();
    let (status, body) = call(
        &app,
        "PATCH",
        "/api/params",
        Some(TOKEN),
        Some(json!({"bap": false, "zeta_low": 0.2, "damping_mode": "high"})),
    )
    .await;
    assert_eq!(status, StatusCode::OK, "{body}");
    let (_, params) = call(&app, "GET", "/api/params", Some(TOKEN), None).await;
    assert_eq!(params, body);
    assert_eq!(params["bap"], false);
    assert_eq!(params["zeta_low"], 0.2);
    let (_, state) = call(&app, "GET", "/api/state", Some(TOKEN), None).await;
    assert_eq!(state["bap"], false, "the loop has it: {state}");
    assert_eq!(state["damping_mode"], "high");

    let (status, err) = call(
        &app,
        "PATCH",
        "/api/params",
        Some(TOKEN),
        Some(json!({"k1": 5.0, "mass_xy": -1.0})),
    )
    .await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);
    assert_eq!(err["field"], "mass_xy");
    assert_eq!(err["rule"], "must be finite and > 0");
    let (status, err) = call(
        &app,
        "PATCH",
        "/api/params",
        Some(TOKEN),
        Some(json!({"k1": 5.0, "mass": 3.0})),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    assert_eq!(err["field"], "mass");
    let (status, _) = call(
        &app,
        "PATCH",
        "/api/params",
        Some(TOKEN),
        Some(json!({"bap": "yes"})),
    )
    .await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    let (_, after) = call(&app, "GET", "/api/params", Some(TOKEN), None).await;
    assert_eq!(after, params, "nothing applied");
    server.stop().await;
}

#[tokio::test]
async fn control_state_machine_over_http() {
    let (server, app) = start();
    let post = |path: &'static str| {
        let app = app.clone();
        async move { call(&app, "POST", path, Some(TOKEN), None).await }
    };
    let (s, b) = post("/api/control/start").await;
    assert_eq!(
        (s, b["control"].clone()),
        (StatusCode::OK, json!("running"))
    );
    let (s, b) = post("/api/control/reset").await;
    assert_eq!(s, StatusCode::CONFLICT);
    assert!(
        b["rule"].as_str().is_some_and(|r| r.contains("stop first")),
        "{b}"
    );
    let (s, b) = post("/api/control/estop").await;
    assert_eq!(
        (s, b["control"].clone()),
        (StatusCode::OK, json!("estopped"))
    );
    let press = b["estop"]["seq"].as_u64().expect("the press's number");
    assert_eq!(b["estop"]["source"], "rest", "{b}");
    let (s, b) = post("/api/control/start").await;
    assert_eq!(s, StatusCode::CONFLICT, "latched: {b}");
    // A reset must name the latest e-stop (DESIGN §8) ...
    let (s, b) = post("/api/control/reset").await;
    assert_eq!(s, StatusCode::CONFLICT, "{b}");
    assert!(
        b["rule"].as_str().is_some_and(|r| r.contains("must name")),
        "{b}"
    );
    let reset = |estop: u64| {
        let app = app.clone();
        async move {
            call(
                &app,
                "POST",
                "/api/control/reset",
                Some(TOKEN),
                Some(json!({ "estop": estop })),
            )
            .await
        }
    };
    let (s, b) = reset(press + 1).await;
    assert_eq!(s, StatusCode::CONFLICT, "a press that never happened: {b}");
    let (_, state) = call(&app, "GET", "/api/state", Some(TOKEN), None).await;
    assert_eq!(state["control"], "estopped", "{state}");
    assert_eq!(state["estop"]["latched"], true, "{state}");
    let (s, b) = reset(press).await;
    assert_eq!((s, b["control"].clone()), (StatusCode::OK, json!("idle")));
    // ... and it does not restart.
    let (_, state) = call(&app, "GET", "/api/state", Some(TOKEN), None).await;
    assert_eq!(state["control"], "idle", "{state}");
    assert_eq!(state["estop"]["latched"], false, "{state}");
    let (s, b) = post("/api/control/stop").await;
    assert_eq!((s, b["control"].clone()), (StatusCode::OK, json!("idle")));
    let (_, state) = call(&app, "GET", "/api/state", Some(TOKEN), None).await;
    assert_eq!(state["backend"], "sim");
    assert_eq!(state["links"]["robot"], "ok");
    assert!(
        state["loop"]["ticks"].is_u64() && state["loop"]["lateness"]["p99_us"].is_number(),
        "{state}"
    );
    server.stop().await;
}

#[tokio::test]
async fn sim_inputs_are_validated() {
    let (server, app) = start();
    let (s, b) = call(
        &app,
        "POST",
        "/api/sim/hand",
        Some(TOKEN),
        Some(json!({"fx": 10.0, "tau": 0.5})),
    )
    .await;
    assert_eq!(
        (s, b["person"].clone()),
        (StatusCode::OK, json!("operator"))
    );
    let (s, b) = call(
        &app,
        "POST",
        "/api/sim/hand",
        Some(TOKEN),
        Some(json!({"fx": 1e6})),
    )
    .await;
    assert_eq!(
        (s, b["field"].clone()),
        (StatusCode::UNPROCESSABLE_ENTITY, json!("fx"))
    );
    let (s, b) = call(
        &app,
        "POST",
        "/api/sim/hand",
        Some(TOKEN),
        Some(json!({"fz": 1.0})),
    )
    .await;
    assert_eq!(
        (s, b["field"].clone()),
        (StatusCode::BAD_REQUEST, json!("fz"))
    );
    let (s, b) = call(
        &app,
        "POST",
        "/api/sim/scenario",
        Some(TOKEN),
        Some(json!({"scenario": "arc", "angle_deg": 90.0})),
    )
    .await;
    assert_eq!((s, b["person"].clone()), (StatusCode::OK, json!("arc")));
    let (s, b) = call(
        &app,
        "POST",
        "/api/sim/scenario",
        Some(TOKEN),
        Some(json!({"scenario": "translate", "move_time_s": -1.0})),
    )
    .await;
    assert_eq!(
        (s, b["field"].clone()),
        (StatusCode::UNPROCESSABLE_ENTITY, json!("move_time_s"))
    );
    let scenario = |body: Value| {
        let app = app.clone();
        async move { call(&app, "POST", "/api/sim/scenario", Some(TOKEN), Some(body)).await }
    };
    let (s, b) = scenario(json!({"scenario": "spin"})).await;
    assert_eq!(
        (s, b["field"].clone()),
        (StatusCode::UNPROCESSABLE_ENTITY, json!("scenario"))
    );
    let (s, b) = scenario(json!({"distance_m": 1.0})).await;
    assert_eq!(
        (s, b["field"].clone()),
        (StatusCode::UNPROCESSABLE_ENTITY, json!("scenario"))
    );
    let (s, b) = scenario(json!({"scenario": "arc", "wobble": 1.0})).await;
    assert_eq!(
        (s, b["field"].clone()),
        (StatusCode::BAD_REQUEST, json!("wobble"))
    );
    server.stop().await;
}

#[tokio::test]
async fn openapi_document_lists_exactly_the_routes() {
    let (server, app) = start();
    let (s, doc) = call(&app, "GET", "/api/openapi.json", Some(TOKEN), None).await;
    assert_eq!(s, StatusCode::OK);
    let mut documented: Vec<(String, String)> = Vec::new();
    for (path, item) in doc["paths"].as_object().expect("paths") {
        for method in item.as_object().expect("item").keys() {
            documented.push((method.to_uppercase(), path.clone()));
        }
    }
    let mut routed: Vec<(String, String)> = ROUTES
        .iter()
        .map(|(m, p)| (m.as_str().to_owned(), (*p).to_owned()))
        .collect();
    documented.sort();
    routed.sort();
    assert_eq!(documented, routed);
    // Every listed route exists (answers something other than 404); a
    // templated path names no real batch or file, so it may 404.
    for (method, path) in ROUTES.iter().filter(|(_, p)| !p.contains('{')) {
        let (s, _) = call(&app, method.as_str(), path, Some(TOKEN), None).await;
        assert_ne!(s, StatusCode::NOT_FOUND, "{method} {path}");
    }
    let (s, b) = call(&app, "GET", "/api/nothing", Some(TOKEN), None).await;
    assert_eq!(s, StatusCode::NOT_FOUND);
    assert!(b["error"].is_string());
    server.stop().await;
}

/// The schema the served OpenAPI document gives `method path` for `status`.
fn documented_schema(doc: &Value, method: &str, path: &str, status: StatusCode) -> Value {
    doc["paths"][path][method.to_lowercase()]["responses"][status.as_str()]["content"]
        ["application/json"]["schema"]
        .clone()
}

/// The contract test of issue 12: every reply the real handlers give —
/// successes and refusals — holds to the schema the OpenAPI document
/// generates from `tandem_core::protocol`, strictly: a field the handler
/// writes that the type does not declare, or one the type requires that
/// the handler leaves out, fails with its path.
#[tokio::test]
async fn every_reply_holds_to_its_generated_schema() {
    let (server, app) = start();
    let (_, doc) = call(&app, "GET", "/api/openapi.json", Some(TOKEN), None).await;
    let calls: Vec<(&str, &str, &str, Option<Value>, StatusCode)> = vec![
        ("GET", "/api/health", "/api/health", None, StatusCode::OK),
        ("GET", "/api/state", "/api/state", None, StatusCode::OK),
        ("GET", "/api/params", "/api/params", None, StatusCode::OK),
        (
            "PATCH",
            "/api/params",
            "/api/params",
            Some(json!({"k1": 11.0})),
            StatusCode::OK,
        ),
        (
            "PATCH",
            "/api/params",
            "/api/params",
            Some(json!({"mass": 1.0})),
            StatusCode::BAD_REQUEST,
        ),
        (
            "PATCH",
            "/api/params",
            "/api/params",
            Some(json!({"k1": -1.0})),
            StatusCode::UNPROCESSABLE_ENTITY,
        ),
        (
            "POST",
            "/api/control/start",
            "/api/control/start",
            None,
            StatusCode::OK,
        ),
        (
            "POST",
            "/api/control/reset",
            "/api/control/reset",
            None,
            StatusCode::CONFLICT,
        ),
        (
            "POST",
            "/api/control/stop",
            "/api/control/stop",
            None,
            StatusCode::OK,
        ),
        (
            "POST",
            "/api/control/estop",
            "/api/control/estop",
            None,
            StatusCode::OK,
        ),
        ("GET", "/api/state", "/api/state", None, StatusCode::OK),
        (
            "POST",
            "/api/sim/hand",
            "/api/sim/hand",
            Some(json!({"fx": 1.0})),
            StatusCode::OK,
        ),
        (
            "POST",
            "/api/sim/scenario",
            "/api/sim/scenario",
            Some(json!({"scenario": "arc"})),
            StatusCode::OK,
        ),
        (
            "POST",
            "/api/calibration/record",
            "/api/calibration/record",
            Some(json!({"duration_s": 1.0})),
            StatusCode::CONFLICT,
        ),
        (
            "POST",
            "/api/experiments",
            "/api/experiments",
            Some(json!({"runs": [{"scenario": "translate", "params": {"k1": -1.0}}]})),
            StatusCode::UNPROCESSABLE_ENTITY,
        ),
        (
            "GET",
            "/api/experiments/none",
            "/api/experiments/{id}",
            None,
            StatusCode::NOT_FOUND,
        ),
        (
            "GET",
            "/api/recordings",
            "/api/recordings",
            None,
            StatusCode::OK,
        ),
    ];
    for (method, uri, path, body, want) in calls {
        let (status, reply) = call(&app, method, uri, Some(TOKEN), body).await;
        assert_eq!(status, want, "{method} {uri}: {reply}");
        let schema = documented_schema(&doc, method, path, status);
        assert!(schema.is_object(), "{method} {path} {status} is documented");
        tandem_core::protocol::conformance::check_in(&doc, &schema, &reply)
            .unwrap_or_else(|e| panic!("{method} {uri} → {status}: {e}\n{reply}"));
    }
    // The latched e-stop shows in the state, in its documented shape.
    let (_, state) = call(&app, "GET", "/api/state", Some(TOKEN), None).await;
    assert_eq!(state["estop"]["latched"], true, "{state}");
    // A batch: accepted, then its report.
    let runs = json!({"runs": [{"scenario": "translate", "duration_s": 0.1}]});
    let (status, accepted) = call(&app, "POST", "/api/experiments", Some(TOKEN), Some(runs)).await;
    assert_eq!(status, StatusCode::ACCEPTED, "{accepted}");
    let schema = documented_schema(&doc, "POST", "/api/experiments", status);
    tandem_core::protocol::conformance::check_in(&doc, &schema, &accepted).expect("accepted");
    let id = accepted["id"].as_str().expect("an id");
    let (status, report) = call(
        &app,
        "GET",
        &format!("/api/experiments/{id}"),
        Some(TOKEN),
        None,
    )
    .await;
    let schema = documented_schema(&doc, "GET", "/api/experiments/{id}", status);
    tandem_core::protocol::conformance::check_in(&doc, &schema, &report)
        .unwrap_or_else(|e| panic!("report: {e}\n{report}"));
    // Without a token: the error body.
    let (status, reply) = call(&app, "GET", "/api/state", None, None).await;
    let schema = documented_schema(&doc, "GET", "/api/state", status);
    tandem_core::protocol::conformance::check_in(&doc, &schema, &reply).expect("401 body");
    server.stop().await;
}

/// The stream's own messages: the pump's batch encoding is the protocol's
/// `telemetry` message, field for field (the hello and lagged notes are
/// built from the protocol types themselves).
#[test]
fn the_telemetry_batch_is_the_protocol_message() {
    use tandem_core::protocol::reply_schema_for;
    use tandem_core::protocol::ws::ServerMessage;
    use tandem_core::telemetry::TelemetryRecord;
    let records = [TelemetryRecord::default(); 3];
    let text = crate::telemetry::TelemetryBatch::encode(&records);
    let message: Value = serde_json::from_str(text.as_str()).expect("json");
    tandem_core::protocol::conformance::check(&reply_schema_for::<ServerMessage>(), &message)
        .unwrap_or_else(|e| panic!("{e}\n{message}"));
    let parsed = ServerMessage::parse(text.as_str()).expect("a protocol message");
    assert!(matches!(parsed, ServerMessage::Telemetry(b) if b.records == records));
}

/// Every `$ref` of the generated document resolves inside it, and every
/// request body and JSON reply names a schema.
#[test]
fn the_generated_document_is_self_contained() {
    fn refs<'a>(v: &'a Value, out: &mut Vec<&'a str>) {
        match v {
            Value::Object(o) => {
                if let Some(Value::String(r)) = o.get("$ref") {
                    out.push(r);
                }
                o.values().for_each(|c| refs(c, out));
            }
            Value::Array(a) => a.iter().for_each(|c| refs(c, out)),
            _ => {}
        }
    }
    let doc: Value = serde_json::from_str(openapi::openapi_json()).expect("json");
    let mut all = Vec::new();
    refs(&doc, &mut all);
    assert!(all.len() > 20, "{} refs", all.len());
    for r in all {
        let pointer = r.strip_prefix('#').expect("a local ref");
        assert!(doc.pointer(pointer).is_some(), "{r} does not resolve");
    }
    for name in [
        "StateReply",
        "ControlReply",
        "ErrorBody",
        "Params",
        "ParamsPatch",
    ] {
        assert!(doc["components"]["schemas"][name].is_object(), "{name}");
    }
}

/// The go1 backend's `hardware` part of `GET /api/state` holds to the
/// document's schema too (the router tests run the sim backend, which has
/// none): the links' report as the state handler writes it.
#[test]
fn the_hardware_report_holds_to_the_document() {
    use std::sync::Arc;

    use tandem_core::plausibility::PlausibilityConfig;

    use crate::backend::go1_status::HardwareStatus;
    use crate::links::sensor_gate::GateBoard;
    use crate::links::serial_health::{Counters, SerialHealthReader};

    let status = HardwareStatus::new(
        "192.168.123.161:8082".parse().expect("addr"),
        Some("0.0.0.0:8090".parse().expect("addr")),
        "/dev/ttyACM0".into(),
        SerialHealthReader::new(Arc::new(Counters::default())),
        GateBoard::new(PlausibilityConfig::default()),
    );
    let report = serde_json::to_value(status.report()).expect("json");
    let doc: Value = serde_json::from_str(openapi::openapi_json()).expect("json");
    let hardware = &doc["components"]["schemas"]["StateReply"]["properties"]["hardware"];
    assert!(hardware.is_object(), "documented: {hardware}");
    tandem_core::protocol::conformance::check_in(&doc, hardware, &report)
        .unwrap_or_else(|e| panic!("{e}\n{report}"));
    // Strictly: a counter the type does not declare fails.
    let mut extra = report.clone();
    extra["robot"]["invented"] = json!(1);
    tandem_core::protocol::conformance::check_in(&doc, hardware, &extra)
        .expect_err("an undeclared counter");
}
