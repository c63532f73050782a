//! The Foxglove port's services (the Call Service panel): start, stop,
//! e-stop and reset, each the API's own action with the same body and the
//! transition table's answer. On a read-only port every one but the
//! e-stop is refused before anything is queued.

use tandem_core::control::EstopSource;
use tandem_core::foxglove_ws::{Service, ServiceSchema};
use tandem_core::protocol::control::{ControlReply, EmptyBody, ResetBody};
use tandem_core::protocol::schemars::JsonSchema;
use tandem_core::protocol::trial::TrialLabels;
use tandem_core::protocol::{reply_schema_for, schema_for};

use crate::api::ApiError;
use crate::api::AppState;
use crate::api::actions::{self, Action};

/// What a service does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `POST /api/control/start` (the body: a trial's labels, or `{}`).
    Start,
    /// `POST /api/control/stop`.
    Stop,
    /// `POST /api/control/estop` (source `foxglove`); always allowed.
    Estop,
    /// `POST /api/control/reset` (`{"estop": N}` while e-stopped).
    Reset,
}

/// The services, by id (index + 1).
pub const SERVICES: [(&str, Kind); 4] = [
    ("/tandem/start", Kind::Start),
    ("/tandem/stop", Kind::Stop),
    ("/tandem/estop", Kind::Estop),
    ("/tandem/reset", Kind::Reset),
];

fn schema<T: JsonSchema>(name: &'static str, request: bool) -> ServiceSchema {
    let s = if request {
        schema_for::<T>()
    } else {
        reply_schema_for::<T>()
    };
    ServiceSchema {
        encoding: "json",
        schema_name: name,
        schema_encoding: "jsonschema",
        schema: s.to_string(),
    }
}

/// The advertisement.
#[must_use]
pub fn advertised() -> Vec<Service> {
    SERVICES
        .iter()
        .enumerate()
        .map(|(i, (name, kind))| {
            let request = match kind {
                Kind::Start => schema::<TrialLabels>("tandem.StartRequest", true),
                Kind::Reset => schema::<ResetBody>("tandem.ResetRequest", true),
                Kind::Stop | Kind::Estop => schema::<EmptyBody>("tandem.Empty", true),
            };
            let response = schema::<ControlReply>("tandem.ControlReply", false);
            Service {
                id: u32::try_from(i + 1).unwrap_or(u32::MAX),
                name,
                kind: "tandem.Control",
                request_schema: request.schema.clone(),
                response_schema: response.schema.clone(),
                request,
                response,
            }
        })
        .collect()
}

/// An API error as one line: what, the field, the rule.
#[must_use]
pub fn error_text(e: &ApiError) -> String {
    let body = e.body();
    let mut text = body.error;
    if let Some(field) = body.field.filter(|f| !text.contains(f.as_str())) {
        text = format!("{field}: {text}");
    }
    if let Some(rule) = body.rule.filter(|r| !text.contains(r.as_str())) {
        text = format!("{text} (rule: {rule})");
    }
    text
}

/// Whether service `id` is the e-stop: pressed at once, before any limit
/// on a client's pending requests applies.
#[must_use]
pub fn is_estop(id: u32) -> bool {
    usize::try_from(id)
        .ok()
        .and_then(|i| i.checked_sub(1))
        .and_then(|i| SERVICES.get(i))
        .is_some_and(|(_, kind)| *kind == Kind::Estop)
}

/// Confirms an e-stop already pressed: the reply's JSON, or why not.
pub async fn confirm_estop(
    state: &AppState,
    press: tandem_core::control::EstopPress,
) -> Result<Vec<u8>, String> {
    actions::confirm_estop(state, press)
        .await
        .map(|r| serde_json::to_vec(&r).unwrap_or_default())
        .map_err(|e| format!("/tandem/estop: {}", error_text(&e)))
}

/// Calls service `id` with `data` (JSON): the reply's JSON, or why not.
pub async fn call(
    state: &AppState,
    control: bool,
    id: u32,
    encoding: &str,
    data: &[u8],
) -> Result<Vec<u8>, String> {
    let Some((name, kind)) = usize::try_from(id)
        .ok()
        .and_then(|i| i.checked_sub(1))
        .and_then(|i| SERVICES.get(i))
    else {
        return Err(format!("no service {id}"));
    };
    if encoding != "json" {
        return Err(format!(
            "{name}: the request encoding must be json, not {encoding:?}"
        ));
    }
    if *kind != Kind::Estop && !control {
        return Err(format!(
            "{name}: this Foxglove port is read-only (start the server with --foxglove-control); only /tandem/estop is allowed"
        ));
    }
    let body = data.to_vec();
    let reply = match kind {
        Kind::Estop => actions::estop(state, EstopSource::Foxglove).await,
        Kind::Start => actions::control(state, Action::Start, body).await,
        Kind::Stop => actions::control(state, Action::Stop, body).await,
        Kind::Reset => actions::control(state, Action::Reset, body).await,
    };
    reply
        .map(|r| serde_json::to_vec(&r).unwrap_or_default())
        .map_err(|e| format!("{name}: {}", error_text(&e)))
}
