//! The contract: the OpenAPI document lists exactly the routes,
//! is self-contained, and every real reply holds to its generated schema.

use super::*;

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
    let mut routed: Vec<(String, String)> = served_routes()
        .iter()
        .map(|r| (r.method.as_str().to_owned(), r.path.to_owned()))
        .collect();
    documented.sort();
    routed.sort();
    assert_eq!(documented, routed);
    // The router serves every declared route, each once.
    let mut served = served_routes();
    served.sort();
    let mut declared = routes::ALL.to_vec();
    declared.sort();
    assert_eq!(served, declared);
    // Every listed route exists (answers something other than 404); a
    // templated path names no real batch or file, so it may 404.
    for route in served_routes().iter().filter(|r| !r.path.contains('{')) {
        let (method, path) = (route.method, route.path);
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

/// The contract test: every reply the real handlers give —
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

    use tandem_core::mighty::plausibility::PlausibilityConfig;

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
