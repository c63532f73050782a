//! `GET /api/openapi.json`: the OpenAPI 3.1 document, built from the wire
//! types of `tandem_core::protocol` — every request and reply
//! schema under `components/schemas` is generated from the type the
//! handler reads or writes, so the document cannot drift from the server.
//! What the types cannot say (summaries, status codes, path parameters)
//! is the table in `ops.rs`, each operation naming its route's one
//! declaration (`tandem_core::protocol::routes`); a test checks it lists
//! exactly the routes the router serves.
//! The document is built once, on first request.

use std::sync::OnceLock;

use crate::backend::go2_status::LinksReport;
use axum::http::header::CONTENT_TYPE;
use axum::response::IntoResponse;
use serde_json::{Map, Value, json};
use tandem_core::protocol::schemars::generate::Contract;
use tandem_core::protocol::schemars::{JsonSchema, SchemaGenerator};
use tandem_core::protocol::{
    self, calibration, control, error, experiments, params, preflight, recordings, shadow,
    sign_check, sim, state, trial, ws,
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
    /// The route (its one declaration, `tandem_core::protocol::routes`).
    route: tandem_core::protocol::routes::Route,
    id: &'static str,
    summary: &'static str,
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

// The table of operations, one entry per route.
mod ops;
mod ops_first_hour;
use ops::OPS;
use ops_first_hour::FIRST_HOUR_OPS;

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
        "security": if !op.route.is_public() { json!([{ "bearer": [] }, { "token": [] }]) } else { json!([]) },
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
    for op in OPS.iter().chain(FIRST_HOUR_OPS) {
        let item = paths
            .entry(op.route.path)
            .or_insert_with(|| Value::Object(Map::new()));
        item[op.route.method.openapi_key()] = operation(op, &mut g, &error);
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
