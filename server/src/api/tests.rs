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
    for route in served_routes().iter().filter(|r| !r.is_public()) {
        let (method, path) = (route.method, route.path);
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
    // A value of the wrong type names its field (it used to say only
    // "invalid type … at line 1 column 11").
    for (body, field) in [
        (json!({"bap": "yes"}), "bap"),
        (json!({"k1": 1.0, "k2": "NaN"}), "k2"),
    ] {
        let (status, err) = call(&app, "PATCH", "/api/params", Some(TOKEN), Some(body)).await;
        assert_eq!(status, StatusCode::BAD_REQUEST);
        assert_eq!(err["field"], field, "{err}");
        assert!(
            err["error"]
                .as_str()
                .is_some_and(|e| e.contains(field) && !e.contains("line 1")),
            "{err}"
        );
    }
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

// The replies against the generated OpenAPI document.
#[path = "contract_tests.rs"]
mod contract;
