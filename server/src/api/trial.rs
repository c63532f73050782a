//! `GET|PUT /api/trial`: the labels of the next trials. A PUT
//! sets the whole object (a key left out becomes `""`): 400 for malformed
//! JSON or an unknown key (named), 422 naming the label and the rule it
//! breaks, and then nothing changes. The labels hold until changed; a
//! trial takes the ones in force when it starts (the recorder reads the
//! store then), so a PUT during a trial labels the next one.

use std::sync::Arc;

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::protocol::trial::{TrialLabels, TrialReply};

use super::error::ApiError;
use crate::operator::{Operator, body};

/// The labels now.
pub async fn get_trial(State(op): State<Arc<Operator>>) -> Json<TrialReply> {
    Json(op.labels())
}

/// Sets the labels of the next trials; answers with the labels stored.
pub async fn put_trial(
    State(op): State<Arc<Operator>>,
    body: Bytes,
) -> Result<Json<TrialReply>, ApiError> {
    let labels: TrialLabels = serde_json::from_slice(&body).map_err(|e| body::bad_json(&e))?;
    Ok(Json(op.set_labels(labels)?))
}

#[cfg(test)]
mod tests {
    use axum::Router;
    use axum::body::Body;
    use axum::http::{Request, StatusCode};
    use http_body_util::BodyExt;
    use serde_json::{Value, json};
    use tower::ServiceExt;

    use super::super::{openapi, router};
    use crate::{Server, ServerConfig};

    const TOKEN: &str = "test-token-trial";

    fn start() -> (Server, Router) {
        let mut c = ServerConfig::default();
        c.control.realtime_priority = 0;
        c.control.lock_memory = false;
        c.recordings_dir = None;
        let server = Server::start(&c, TOKEN.to_owned()).expect("start");
        let app = router(server.state());
        (server, app)
    }

    /// `method uri` with the token, `body` sent as `content_type`, any
    /// extra headers.
    async fn send(
        app: &Router,
        method: &str,
        uri: &str,
        body: Option<(&str, String)>,
        headers: &[(&str, &str)],
    ) -> (StatusCode, Value) {
        let mut req = Request::builder()
            .method(method)
            .uri(uri)
            .header("authorization", format!("Bearer {TOKEN}"));
        for (k, v) in headers {
            req = req.header(*k, *v);
        }
        let body = match body {
            Some((content_type, text)) => {
                req = req.header("content-type", content_type);
                Body::from(text)
            }
            None => Body::empty(),
        };
        let resp = app
            .clone()
            .oneshot(req.body(body).expect("request"))
            .await
            .expect("infallible");
        let status = resp.status();
        let bytes = resp.into_body().collect().await.expect("body").to_bytes();
        (
            status,
            serde_json::from_slice(&bytes).unwrap_or(Value::Null),
        )
    }

    async fn json_call(
        app: &Router,
        method: &str,
        uri: &str,
        body: Option<Value>,
    ) -> (StatusCode, Value) {
        let body = body.map(|b| ("application/json", b.to_string()));
        send(app, method, uri, body, &[]).await
    }

    /// Holds `reply` to the document's schema for `method path status`.
    fn documented(method: &str, path: &str, status: StatusCode, reply: &Value) {
        let doc: Value = serde_json::from_str(openapi::openapi_json()).expect("json");
        let schema =
            doc["paths"][path][method]["responses"][status.as_str()]["content"]["application/json"]
                ["schema"]
                .clone();
        assert!(schema.is_object(), "{method} {path} {status} is documented");
        tandem_core::protocol::conformance::check_in(&doc, &schema, reply)
            .unwrap_or_else(|e| panic!("{method} {path} → {status}: {e}\n{reply}"));
    }

    #[tokio::test]
    async fn put_get_and_refusals_that_change_nothing() {
        let (server, app) = start();
        let (s, empty) = json_call(&app, "GET", "/api/trial", None).await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(empty, json!({"subject": "", "condition": "", "notes": ""}));
        documented("get", "/api/trial", s, &empty);
        let labels = json!({"subject": "S07", "condition": "bap on", "notes": "first\nsecond"});
        let (s, put) = json_call(&app, "PUT", "/api/trial", Some(labels.clone())).await;
        assert_eq!((s, &put), (StatusCode::OK, &labels));
        documented("put", "/api/trial", s, &put);
        let (_, got) = json_call(&app, "GET", "/api/trial", None).await;
        assert_eq!(got, labels);

        let long = json!({"subject": "x".repeat(201)});
        let (s, e) = json_call(&app, "PUT", "/api/trial", Some(long)).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{e}");
        assert_eq!(e["field"], "subject");
        assert_eq!(e["rule"], "must be at most 200 characters");
        documented("put", "/api/trial", s, &e);
        let (s, e) = json_call(
            &app,
            "PUT",
            "/api/trial",
            Some(json!({"condition": "a\u{1b}b"})),
        )
        .await;
        assert_eq!(
            (s, e["field"].clone()),
            (StatusCode::UNPROCESSABLE_ENTITY, json!("condition"))
        );
        let (s, e) = json_call(&app, "PUT", "/api/trial", Some(json!({"subjects": "S1"}))).await;
        assert_eq!(
            (s, e["field"].clone()),
            (StatusCode::BAD_REQUEST, json!("subjects"))
        );
        documented("put", "/api/trial", s, &e);
        let (s, _) = json_call(&app, "PUT", "/api/trial", Some(json!({"notes": 1}))).await;
        assert_eq!(s, StatusCode::BAD_REQUEST);
        let (s, _) = json_call(&app, "PUT", "/api/trial", None).await;
        assert_eq!(s, StatusCode::BAD_REQUEST, "a PUT needs its object");
        // The guard: not JSON, a foreign page, no token.
        let text = Some(("text/plain", json!({"subject": "T"}).to_string()));
        let (s, _) = send(&app, "PUT", "/api/trial", text, &[]).await;
        assert_eq!(s, StatusCode::UNSUPPORTED_MEDIA_TYPE);
        let body = Some(("application/json", json!({"subject": "T"}).to_string()));
        let (s, _) = send(
            &app,
            "PUT",
            "/api/trial",
            body,
            &[("origin", "http://evil.example")],
        )
        .await;
        assert_eq!(s, StatusCode::FORBIDDEN);
        let (_, after) = json_call(&app, "GET", "/api/trial", None).await;
        assert_eq!(after, labels, "nothing changed");
        // Absent keys become empty: a PUT is the whole object.
        let (_, put) = json_call(&app, "PUT", "/api/trial", Some(json!({"subject": "S08"}))).await;
        assert_eq!(put, json!({"subject": "S08", "condition": "", "notes": ""}));
        server.stop().await;
    }

    #[tokio::test]
    async fn a_start_may_carry_labels() {
        let (server, app) = start();
        let first = json!({"subject": "S01", "condition": "a", "notes": ""});
        json_call(&app, "PUT", "/api/trial", Some(first.clone())).await;
        // Broken labels: 422, nothing queued, nothing changed.
        let bad = json!({"subject": "S02", "notes": "\u{7}"});
        let (s, e) = json_call(&app, "POST", "/api/control/start", Some(bad)).await;
        assert_eq!(
            (s, e["field"].clone()),
            (StatusCode::UNPROCESSABLE_ENTITY, json!("notes")),
            "{e}"
        );
        documented("post", "/api/control/start", s, &e);
        let (s, e) = json_call(
            &app,
            "POST",
            "/api/control/start",
            Some(json!({"subjet": "x"})),
        )
        .await;
        assert_eq!(
            (s, e["field"].clone()),
            (StatusCode::BAD_REQUEST, json!("subjet"))
        );
        let (_, state) = json_call(&app, "GET", "/api/state", None).await;
        assert_eq!(state["control"], "idle", "{state}");
        assert_eq!(json_call(&app, "GET", "/api/trial", None).await.1, first);
        // `{}` keeps them; labels set them, then the start runs.
        let (s, _) = json_call(&app, "POST", "/api/control/start", Some(json!({}))).await;
        assert_eq!(s, StatusCode::OK);
        assert_eq!(json_call(&app, "GET", "/api/trial", None).await.1, first);
        json_call(&app, "POST", "/api/control/stop", None).await;
        let second = json!({"subject": "S02", "condition": "b", "notes": "n"});
        let (s, reply) = json_call(&app, "POST", "/api/control/start", Some(second.clone())).await;
        assert_eq!(
            (s, reply["control"].clone()),
            (StatusCode::OK, json!("running")),
            "{reply}"
        );
        assert_eq!(json_call(&app, "GET", "/api/trial", None).await.1, second);
        // A refused start (e-stop latched) puts the labels back.
        let (s, _) = json_call(&app, "POST", "/api/control/estop", None).await;
        assert_eq!(s, StatusCode::OK);
        let third = json!({"subject": "S03"});
        let (s, _) = json_call(&app, "POST", "/api/control/start", Some(third)).await;
        assert_eq!(s, StatusCode::CONFLICT);
        assert_eq!(json_call(&app, "GET", "/api/trial", None).await.1, second);
        server.stop().await;
    }
}
