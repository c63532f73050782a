//! `GET /api/openapi.json`: the OpenAPI 3.1 document, built from the wire
//! types of `tandem_core::protocol` (issue 12) — every request and reply
//! schema under `components/schemas` is generated from the type the
//! handler reads or writes, so the document cannot drift from the server.
//! What the types cannot say (summaries, status codes, path parameters)
//! is the table below; a test checks it lists exactly [`super::ROUTES`].
//! The document is built once, on first request.

use std::sync::OnceLock;

use crate::backend::go1_status::HardwareReport;
use axum::http::header::CONTENT_TYPE;
use axum::response::IntoResponse;
use serde_json::{Map, Value, json};
use tandem_core::protocol::schemars::generate::Contract;
use tandem_core::protocol::schemars::{JsonSchema, SchemaGenerator};
use tandem_core::protocol::{
    self, control, error, experiments, params, recordings, sim, state, trial, ws,
};

/// A schema of a type, its definitions collected by the generator.
type SchemaFn = fn(&mut SchemaGenerator) -> Value;

fn schema<T: JsonSchema>(g: &mut SchemaGenerator) -> Value {
    g.subschema_for::<T>().to_value()
}

/// What a route answers on success.
enum Success {
    /// JSON of this type.
    Json(u16, &'static str, SchemaFn),
    /// A file (content types, no JSON schema).
    File(u16, &'static str, &'static [&'static str]),
    /// The WebSocket switch; its text frames are [`ws::ServerMessage`]s.
    Upgrade,
}

/// One operation: what the types cannot say.
struct Op {
    method: &'static str,
    path: &'static str,
    id: &'static str,
    summary: &'static str,
    /// Needs the token (all but health).
    secured: bool,
    /// Path or query parameters: (name, in, schema).
    parameters: &'static [(&'static str, &'static str, &'static str)],
    body: Option<SchemaFn>,
    ok: Success,
    /// Error statuses, each with its own words where the default's are
    /// not enough.
    errors: &'static [(u16, Option<&'static str>)],
}

const CHANGE: &[(u16, Option<&str>)] = &[
    (400, None),
    (401, None),
    (403, None),
    (409, None),
    (415, None),
    (422, None),
    (503, None),
];

fn default_words(status: u16) -> &'static str {
    match status {
        400 => "Malformed JSON, unknown field or wrong type",
        401 => "Missing or invalid token",
        403 => "A foreign Origin (browsers): refused",
        404 => "Not found",
        409 => "Not allowed in the current state",
        415 => "A body that is not application/json",
        422 => "A value breaks its rule (field and rule named)",
        503 => "The control loop cannot take it now",
        _ => "Refused",
    }
}

const ID: (&str, &str, &str) = ("id", "path", "string");

const OPS: &[Op] = &[
    Op {
        method: "get",
        path: "/api/health",
        id: "health",
        summary: "Liveness; needs no token",
        secured: false,
        parameters: &[],
        body: None,
        ok: Success::Json(200, "Up", schema::<state::HealthReply>),
        errors: &[],
    },
    Op {
        method: "get",
        path: "/api/state",
        id: "getState",
        summary: "Backend, control state, BAP, damping mode, parameters, links, loop statistics",
        secured: true,
        parameters: &[],
        body: None,
        ok: Success::Json(
            200,
            "The state",
            schema::<state::StateReply<HardwareReport>>,
        ),
        errors: &[(401, None), (503, None)],
    },
    Op {
        method: "get",
        path: "/api/params",
        id: "getParams",
        summary: "The parameters in force",
        secured: true,
        parameters: &[],
        body: None,
        ok: Success::Json(200, "All parameters", schema::<params::ParamsReply>),
        errors: &[(401, None), (503, None)],
    },
    Op {
        method: "patch",
        path: "/api/params",
        id: "patchParams",
        summary: "Partial update: all or nothing, effective at the next tick, admittance state kept",
        secured: true,
        parameters: &[],
        body: Some(schema::<params::ParamsRequest>),
        ok: Success::Json(
            200,
            "All parameters after the change",
            schema::<params::ParamsReply>,
        ),
        errors: CHANGE,
    },
    Op {
        method: "post",
        path: "/api/control/start",
        id: "start",
        summary: "Idle → running. The body may carry the trial labels (as PUT /api/trial: validated first, 422 and nothing queued if broken; set before the start is queued, put back if it is refused); none or {} keeps the labels in force",
        secured: true,
        parameters: &[],
        body: Some(schema::<trial::StartBody>),
        ok: Success::Json(
            200,
            "The state once the loop applied it",
            schema::<control::ControlReply>,
        ),
        errors: CHANGE,
    },
    Op {
        method: "post",
        path: "/api/control/stop",
        id: "stop",
        summary: "Ramp the command to zero and go idle",
        secured: true,
        parameters: &[],
        body: Some(schema::<control::EmptyBody>),
        ok: Success::Json(
            200,
            "The state once the loop applied it",
            schema::<control::ControlReply>,
        ),
        errors: CHANGE,
    },
    Op {
        method: "post",
        path: "/api/control/estop",
        id: "estop",
        summary: "Zero velocity at the next tick, latched until reset (never refused)",
        secured: true,
        parameters: &[],
        body: Some(schema::<control::EstopBody>),
        ok: Success::Json(
            200,
            "The state once the loop applied it",
            schema::<control::ControlReply>,
        ),
        errors: &[(401, None), (503, None)],
    },
    Op {
        method: "post",
        path: "/api/control/reset",
        id: "reset",
        summary: "Clear a latch and the controller state (not while running); an e-stop latch only when the body names the latest press. It never restarts.",
        secured: true,
        parameters: &[],
        body: Some(schema::<control::ResetBody>),
        ok: Success::Json(
            200,
            "The state once the loop applied it",
            schema::<control::ControlReply>,
        ),
        errors: CHANGE,
    },
    Op {
        method: "get",
        path: "/api/trial",
        id: "getTrial",
        summary: "The labels of the next trials (subject, condition, notes)",
        secured: true,
        parameters: &[],
        body: None,
        ok: Success::Json(200, "The labels in force", schema::<trial::TrialReply>),
        errors: &[(401, None)],
    },
    Op {
        method: "put",
        path: "/api/trial",
        id: "putTrial",
        summary: "Set the labels of the next trials, the whole object (a key left out becomes \"\"): each at most 200 characters, no control characters (notes may hold line breaks and tabs). A trial takes the labels in force when it starts",
        secured: true,
        parameters: &[],
        body: Some(schema::<trial::TrialLabels>),
        ok: Success::Json(200, "The labels stored", schema::<trial::TrialReply>),
        errors: &[
            (400, None),
            (401, None),
            (403, None),
            (415, None),
            (422, None),
        ],
    },
    Op {
        method: "post",
        path: "/api/sim/hand",
        id: "simHand",
        summary: "The operator's force and moment on the object end (falls back to zero after 200 ms)",
        secured: true,
        parameters: &[],
        body: Some(schema::<sim::HandRequest>),
        ok: Success::Json(200, "Accepted", schema::<sim::SimReply>),
        errors: CHANGE,
    },
    Op {
        method: "post",
        path: "/api/sim/scenario",
        id: "simScenario",
        summary: "Start a scripted person now",
        secured: true,
        parameters: &[],
        body: Some(schema::<sim::ScenarioRequest>),
        ok: Success::Json(200, "Started", schema::<sim::SimReply>),
        errors: CHANGE,
    },
    Op {
        method: "post",
        path: "/api/calibration/record",
        id: "calibrationRecord",
        summary: "Record the MIGHTY's raw pressures for duration_s (go1 backend); the reply is CSV time(sec),p3,p4,p5,p1,p2 for `tandem calibrate`",
        secured: true,
        parameters: &[],
        body: Some(schema::<recordings::RecordRequest>),
        ok: Success::File(
            200,
            "The recording; headers x-tandem-samples and x-tandem-dropped count it",
            &["text/csv"],
        ),
        errors: &[
            (400, None),
            (401, None),
            (403, None),
            (
                409,
                Some("Not the go1 backend, or a recording is already running"),
            ),
            (415, None),
            (422, None),
        ],
    },
    Op {
        method: "post",
        path: "/api/experiments",
        id: "submitExperiment",
        summary: "Queue a batch of simulated runs",
        secured: true,
        parameters: &[],
        body: Some(schema::<experiments::BatchRequest>),
        ok: Success::Json(202, "Queued", schema::<experiments::BatchAccepted>),
        // 422 is `RunErrorBody` (below).
        errors: &[
            (400, Some("Malformed JSON")),
            (401, None),
            (403, None),
            (415, None),
        ],
    },
    Op {
        method: "get",
        path: "/api/experiments/{id}",
        id: "experimentReport",
        summary: "Progress and metrics of a batch",
        secured: true,
        parameters: &[ID],
        body: None,
        ok: Success::Json(200, "The report", schema::<experiments::BatchReport>),
        errors: &[(401, None), (404, Some("No such batch"))],
    },
    Op {
        method: "delete",
        path: "/api/experiments/{id}",
        id: "cancelExperiment",
        summary: "Cancel a batch (finished runs keep their results)",
        secured: true,
        parameters: &[ID],
        body: None,
        ok: Success::Json(
            200,
            "The report, status cancelled",
            schema::<experiments::BatchReport>,
        ),
        errors: &[(401, None), (403, None), (404, Some("No such batch"))],
    },
    Op {
        method: "get",
        path: "/api/experiments/{id}/runs/{file}",
        id: "experimentRunCsv",
        summary: "A run's log CSV (`{k}.csv`, DESIGN §6)",
        secured: true,
        parameters: &[ID, ("file", "path", "string")],
        body: None,
        ok: Success::File(200, "The log CSV", &["text/csv"]),
        errors: &[
            (401, None),
            (404, Some("No such batch or run")),
            (503, None),
        ],
    },
    Op {
        method: "get",
        path: "/api/recordings",
        id: "listRecordings",
        summary: "Recorded trials",
        secured: true,
        parameters: &[],
        body: None,
        ok: Success::Json(200, "The trials", schema::<recordings::RecordingList>),
        errors: &[(401, None), (503, None)],
    },
    Op {
        method: "get",
        path: "/api/recordings/{file}",
        id: "recordingFile",
        summary: "Download `{name}.csv`, `{name}.mcap`, `{name}.events.jsonl` or \
                  `{name}.trial.json`; a bare `{name}` is the trial file as JSON (the \
                  TrialRecord of docs/trials.md); `?columns=authors` gives a CSV's first \
                  18 columns (the authors' header, DESIGN §6), `all` (the default) the \
                  file as it is",
        secured: true,
        parameters: &[("file", "path", "string"), ("columns", "query", "string")],
        body: None,
        ok: Success::File(
            200,
            "The file",
            &[
                "text/csv",
                "application/octet-stream",
                "application/x-ndjson",
                "application/json",
            ],
        ),
        errors: &[
            (401, None),
            (404, Some("No such file")),
            (
                422,
                Some(
                    "`columns` is neither `authors` nor `all`, is given twice, or asks `authors` of a file that is not a trial CSV with the authors' columns",
                ),
            ),
            (503, None),
        ],
    },
    Op {
        method: "get",
        path: "/api/openapi.json",
        id: "openapi",
        summary: "This document",
        secured: true,
        parameters: &[],
        body: None,
        ok: Success::File(200, "OpenAPI 3.1", &["application/json"]),
        errors: &[(401, None)],
    },
    Op {
        method: "get",
        path: "/ws/telemetry",
        id: "telemetry",
        summary: "WebSocket: hello, then batches of tick records, lagged notes (docs/server.md)",
        secured: true,
        parameters: &[("rate", "query", "number")],
        body: None,
        ok: Success::Upgrade,
        errors: &[
            (401, None),
            (
                403,
                Some(
                    "A foreign Origin (not absent, not this server's, not in [server] allowed_origins)",
                ),
            ),
            (422, None),
            (503, None),
        ],
    },
];

fn json_content(schema: Value) -> Value {
    let media = Map::from_iter([("schema".to_owned(), schema)]);
    Value::Object(Map::from_iter([(
        "application/json".to_owned(),
        Value::Object(media),
    )]))
}

fn operation(op: &Op, g: &mut SchemaGenerator, error: &Value) -> Value {
    let mut responses = Map::new();
    match &op.ok {
        Success::Json(status, words, schema) => {
            responses.insert(
                status.to_string(),
                json!({ "description": words, "content": json_content(schema(g)) }),
            );
        }
        Success::File(status, words, kinds) => {
            let content: Map<String, Value> = kinds
                .iter()
                .map(|k| ((*k).to_owned(), json!({ "schema": { "type": "string" } })))
                .collect();
            responses.insert(
                status.to_string(),
                json!({ "description": words, "content": content }),
            );
        }
        Success::Upgrade => {
            responses.insert(
                "101".to_owned(),
                json!({
                    "description": "Switching to the WebSocket protocol; every text frame is one ServerMessage",
                    "content": json_content(schema::<ws::ServerMessage>(g)),
                }),
            );
        }
    }
    for (status, words) in op.errors {
        responses.insert(
            status.to_string(),
            json!({
                "description": words.unwrap_or(default_words(*status)),
                "content": json_content(error.clone()),
            }),
        );
    }
    if op.id == "submitExperiment" {
        responses.insert(
            "422".to_owned(),
            json!({
                "description": "A run breaks a rule (run index and field named)",
                "content": json_content(schema::<experiments::RunErrorBody>(g)),
            }),
        );
    }
    let mut out = json!({
        "operationId": op.id,
        "summary": op.summary,
        "security": if op.secured { json!([{ "bearer": [] }, { "token": [] }]) } else { json!([]) },
        "responses": responses,
    });
    if !op.parameters.is_empty() {
        out["parameters"] = op
            .parameters
            .iter()
            .map(|(name, place, kind)| {
                json!({ "name": name, "in": place, "required": *place == "path", "schema": { "type": kind } })
            })
            .collect();
    }
    if let Some(body) = op.body {
        out["requestBody"] = json!({ "required": true, "content": json_content(body(g)) });
    }
    out
}

/// The document, from the types.
#[must_use]
pub fn build() -> Value {
    let mut g = protocol::settings(Contract::Deserialize, "/components/schemas/").into_generator();
    let error = schema::<error::ErrorBody>(&mut g);
    let mut paths = Map::new();
    for op in OPS {
        let item = paths
            .entry(op.path)
            .or_insert_with(|| Value::Object(Map::new()));
        item[op.method] = operation(op, &mut g, &error);
    }
    json!({
        "openapi": "3.1.0",
        "info": {
            "title": "Tandem server API",
            "version": env!("CARGO_PKG_VERSION"),
            "description": "Live control of the Tandem human–quadruped transport controller. See docs/server.md. Every schema here is generated from the wire types of tandem_core::protocol.",
        },
        "jsonSchemaDialect": "https://json-schema.org/draft/2020-12/schema",
        "components": {
            "securitySchemes": {
                "bearer": { "type": "http", "scheme": "bearer" },
                "token": { "type": "apiKey", "in": "query", "name": "token" },
            },
            "schemas": g.take_definitions(true),
        },
        "paths": paths,
    })
}

/// The document as served (built once).
pub fn openapi_json() -> &'static str {
    static DOC: OnceLock<String> = OnceLock::new();
    DOC.get_or_init(|| serde_json::to_string_pretty(&build()).unwrap_or_default())
}

/// Serves it.
pub async fn document() -> impl IntoResponse {
    ([(CONTENT_TYPE, "application/json")], openapi_json())
}
