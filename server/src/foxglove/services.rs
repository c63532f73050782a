//! The Foxglove port's services (the Call Service panel): start, stop,
//! e-stop, reset and shadow mode, each the operator layer's request with
//! the body REST takes and the loop's answer. On a read-only port every one
//! but the e-stop is refused before anything is queued.

use tandem_core::foxglove::ws::{Service, ServiceSchema};
use tandem_core::protocol::control::{ControlReply, EmptyBody, ResetBody};
use tandem_core::protocol::schemars::JsonSchema;
use tandem_core::protocol::shadow::{ShadowBody, ShadowReply};
use tandem_core::protocol::trial::TrialLabels;
use tandem_core::protocol::{reply_schema_for, schema_for};

use tandem_core::control::{EstopPress, Role};

use crate::operator::{Operator, OperatorError, body};

/// A request of the transition table a service makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Start, with the labels the payload carries (none: those in force).
    Start,
    /// Stop.
    Stop,
    /// Reset, naming the e-stop press it clears.
    Reset,
    /// Enter or leave shadow mode (`PUT /api/shadow`'s body and reply).
    Shadow,
}

/// The services, by id (index + 1): the request each makes, `None` for
/// the e-stop (pressed at once by the session, never queued).
pub const SERVICES: [(&str, Option<Action>); 5] = [
    ("/tandem/start", Some(Action::Start)),
    ("/tandem/stop", Some(Action::Stop)),
    ("/tandem/estop", None),
    ("/tandem/reset", Some(Action::Reset)),
    ("/tandem/shadow", Some(Action::Shadow)),
];

/// What a service call asks for, once [`resolve`]d.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    /// The e-stop: always allowed, whatever the body or the port.
    Estop,
    /// A request of the transition table, by its service name.
    Control(&'static str, Action),
}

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
                Some(Action::Start) => schema::<TrialLabels>("tandem.StartRequest", true),
                Some(Action::Reset) => schema::<ResetBody>("tandem.ResetRequest", true),
                Some(Action::Shadow) => schema::<ShadowBody>("tandem.ShadowRequest", true),
                Some(Action::Stop) | None => schema::<EmptyBody>("tandem.Empty", true),
            };
            let response = if *kind == Some(Action::Shadow) {
                schema::<ShadowReply>("tandem.ShadowReply", false)
            } else {
                schema::<ControlReply>("tandem.ControlReply", false)
            };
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

/// What service `id` with a payload in `encoding` asks for, or why it is
/// refused before anything is queued: no such service, a payload that is
/// not JSON, a read-only port (`control` false). The e-stop is never
/// refused.
///
/// # Errors
/// The refusal, naming the service and the rule.
pub fn resolve(id: u32, encoding: &str, control: bool) -> Result<Call, String> {
    let Some((name, action)) = usize::try_from(id)
        .ok()
        .and_then(|i| i.checked_sub(1))
        .and_then(|i| SERVICES.get(i))
    else {
        return Err(format!("no service {id}"));
    };
    let Some(action) = *action else {
        return Ok(Call::Estop);
    };
    if encoding != "json" {
        return Err(format!(
            "{name}: the request encoding must be json, not {encoding:?}"
        ));
    }
    if !control {
        return Err(format!(
            "{name}: this Foxglove port is read-only (start the server with --foxglove-control); only /tandem/estop is allowed"
        ));
    }
    Ok(Call::Control(name, action))
}

fn reply_json<T: serde::Serialize>(reply: &T) -> Vec<u8> {
    serde_json::to_vec(reply).unwrap_or_default()
}

/// Confirms an e-stop already pressed: the reply's JSON, or why not.
pub async fn confirm_estop(op: &Operator, press: EstopPress) -> Result<Vec<u8>, String> {
    op.confirm_estop(press)
        .await
        .map(|r| reply_json(&r))
        .map_err(|e| format!("/tandem/estop: {e}"))
}

/// Runs `action` (service `name`) with the JSON `payload`: the reply's
/// JSON, or the operator layer's refusal as one line. The port's control
/// is the operator's: it is open only with `--foxglove-control`, on
/// loopback, to trusted origins.
pub async fn run(
    op: &Operator,
    name: &str,
    action: Action,
    payload: &[u8],
) -> Result<Vec<u8>, String> {
    let role = Role::Operator;
    let reply: Result<Vec<u8>, OperatorError> = async {
        let control = match action {
            Action::Start => op.start(role, body::start_labels(payload)?).await,
            Action::Stop => {
                body::optional::<EmptyBody>(payload)?;
                op.stop(role).await
            }
            Action::Reset => {
                let reset: ResetBody = body::optional(payload)?;
                op.reset(role, reset.estop).await
            }
            Action::Shadow => {
                let shadow = op.set_shadow(role, body::shadow(payload)?).await?;
                return Ok(reply_json(&shadow));
            }
        };
        control.map(|r| reply_json(&r))
    }
    .await;
    reply.map_err(|e| format!("{name}: {e}"))
}
