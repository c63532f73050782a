//! A Foxglove client's requests, read on the workers that answer
//! requests: subscriptions and parameter subscriptions change what the
//! session's writer sends; parameter sets and service calls wait for the
//! loop's acknowledgement in a task of their own, so the next request
//! (an e-stop) is read at once; their answers go back through the
//! session's answer queue.

use std::collections::BTreeSet;

use axum::extract::ws::Message;
use tandem_core::control::EstopSource;
use tandem_core::foxglove::channels::COUNT;
use tandem_core::foxglove::ws::{
    ClientMessage, Parameter, ServerMessage, level, parameters_of, parse_service_call, patch_body,
    select, service_response,
};
use tokio::sync::mpsc;

use super::FoxgloveState;
use super::services::{self, Call};
use crate::operator::{Operator, body};

/// Parameter sets and service calls of one client awaiting the loop at
/// once; more are refused, so a flood of requests cannot pile up tasks.
pub const IN_FLIGHT: usize = 8;

/// A client's requests that wait for the loop: each holds a permit.
pub(super) type InFlight = std::sync::Arc<tokio::sync::Semaphore>;

/// A permit for one more request, or the status refusing it.
fn permit(in_flight: &InFlight, what: &str) -> Result<tokio::sync::OwnedSemaphorePermit, Message> {
    in_flight.clone().try_acquire_owned().map_err(|_| {
        status(
            level::ERROR,
            format!("{what} refused: {IN_FLIGHT} requests of this client already wait for the loop; nothing changed"),
        )
    })
}

/// What one client asked for.
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub(super) struct Wants {
    /// The client's subscription id per channel index.
    pub subs: [Option<u32>; COUNT],
    /// Parameter updates: every parameter, or these.
    pub all_params: bool,
    pub params: BTreeSet<String>,
}

pub(super) fn text(m: &ServerMessage) -> Message {
    Message::Text(m.to_text().into())
}

pub(super) fn status(level: u8, message: impl Into<String>) -> Message {
    text(&ServerMessage::Status {
        level,
        message: message.into(),
    })
}

/// A service call's answer: the response frame, or the failure naming why.
fn answer_of(service_id: u32, call_id: u32, result: Result<Vec<u8>, String>) -> Message {
    match result {
        Ok(reply) => Message::Binary(service_response(service_id, call_id, "json", &reply).into()),
        Err(message) => text(&ServerMessage::ServiceCallFailure {
            service_id,
            call_id,
            message,
        }),
    }
}

/// A binary request (a service call): answered by a task; a frame that
/// does not parse is answered at once.
pub(super) fn service_call(
    bytes: &[u8],
    fs: &FoxgloveState,
    answers: &mpsc::Sender<Message>,
    in_flight: &InFlight,
) -> Option<Message> {
    let call = match parse_service_call(bytes) {
        Ok(c) => c,
        Err(why) => return Some(status(level::ERROR, why)),
    };
    let (service_id, call_id) = (call.service_id, call.call_id);
    let fail = |message: String| {
        Some(text(&ServerMessage::ServiceCallFailure {
            service_id,
            call_id,
            message,
        }))
    };
    let (op, answers) = (fs.op.clone(), answers.clone());
    match services::resolve(service_id, call.encoding, fs.config().control) {
        Err(why) => fail(why),
        // The e-stop is pressed now, whatever this client has pending;
        // only its confirmation waits (DESIGN §8: never refused).
        Ok(Call::Estop) => {
            let press = op.press_estop(EstopSource::Foxglove);
            let permit = in_flight.clone().try_acquire_owned().ok();
            tokio::spawn(async move {
                let result = services::confirm_estop(&op, press).await;
                let _ = answers.send(answer_of(service_id, call_id, result)).await;
                drop(permit);
            });
            None
        }
        Ok(Call::Control(name, action)) => {
            let Ok(permit) = in_flight.clone().try_acquire_owned() else {
                return fail(format!(
                    "{IN_FLIGHT} requests of this client already wait for the loop; nothing was done, try again"
                ));
            };
            let body = call.data.to_vec();
            tokio::spawn(async move {
                let result = services::run(&op, name, action, &body).await;
                let _ = answers.send(answer_of(service_id, call_id, result)).await;
                drop(permit);
            });
            None
        }
    }
}

/// A JSON request; what to send back now.
pub(super) fn request(
    raw: &str,
    wants: &mut Wants,
    fs: &FoxgloveState,
    answers: &mpsc::Sender<Message>,
    in_flight: &InFlight,
) -> Vec<Message> {
    let msg: ClientMessage = match serde_json::from_str(raw) {
        Ok(m) => m,
        Err(e) => {
            return vec![status(
                level::ERROR,
                format!("a request Tandem does not read: {e}"),
            )];
        }
    };
    let current = || parameters_of(&fs.op.params());
    match msg {
        ClientMessage::Subscribe { subscriptions } => {
            let mut refused = Vec::new();
            for s in subscriptions {
                let k = usize::try_from(s.channel_id)
                    .ok()
                    .and_then(|c| c.checked_sub(1))
                    .filter(|k| *k < COUNT);
                let taken = wants.subs.contains(&Some(s.id));
                match k {
                    Some(k) if !taken => wants.subs[k] = Some(s.id),
                    Some(_) => refused.push(format!("subscription id {} is in use", s.id)),
                    None => refused.push(format!("no channel {}", s.channel_id)),
                }
            }
            // One status however long the list: a hostile list cannot
            // multiply the answers.
            match refused.len() {
                0 => Vec::new(),
                n => {
                    let shown: Vec<&str> = refused.iter().take(5).map(String::as_str).collect();
                    let more = if n > 5 {
                        format!(" and {} more", n - 5)
                    } else {
                        String::new()
                    };
                    vec![status(
                        level::ERROR,
                        format!("subscribe: {}{more}", shown.join("; ")),
                    )]
                }
            }
        }
        ClientMessage::Unsubscribe { subscription_ids } => {
            for slot in &mut wants.subs {
                if slot.is_some_and(|id| subscription_ids.contains(&id)) {
                    *slot = None;
                }
            }
            Vec::new()
        }
        ClientMessage::GetParameters {
            parameter_names,
            id,
        } => {
            vec![text(&ServerMessage::ParameterValues {
                parameters: select(current(), &parameter_names),
                id,
            })]
        }
        ClientMessage::SubscribeParameterUpdates { parameter_names } => {
            if parameter_names.is_empty() {
                wants.all_params = true;
            }
            wants.params.extend(parameter_names);
            Vec::new()
        }
        ClientMessage::UnsubscribeParameterUpdates { parameter_names } => {
            if parameter_names.is_empty() {
                wants.all_params = false;
                wants.params.clear();
            }
            for n in &parameter_names {
                wants.params.remove(n);
            }
            Vec::new()
        }
        ClientMessage::SetParameters { parameters, id } => {
            set_parameters(&parameters, id, fs, answers, in_flight)
        }
        ClientMessage::Advertise {} | ClientMessage::Unadvertise {} => {
            vec![status(
                level::ERROR,
                "client publishing is not offered (no clientPublish capability)",
            )]
        }
        ClientMessage::SubscribeConnectionGraph {}
        | ClientMessage::UnsubscribeConnectionGraph {} => {
            vec![status(level::ERROR, "the connection graph is not offered")]
        }
        ClientMessage::FetchAsset {} => vec![status(level::ERROR, "assets are not offered")],
    }
}

/// A set: refused at once on a read-only port or when the protocol
/// cannot carry it; else `PATCH /api/params` in a task, answered with a
/// status naming the field and rule on refusal, and the values in force
/// afterwards when the request had an id (so a panel shows what holds).
fn set_parameters(
    parameters: &[Parameter],
    id: Option<String>,
    fs: &FoxgloveState,
    answers: &mpsc::Sender<Message>,
    in_flight: &InFlight,
) -> Vec<Message> {
    let names: Vec<String> = parameters.iter().map(|p| p.name.clone()).collect();
    let now = move |op: &Operator, id: Option<String>| {
        text(&ServerMessage::ParameterValues {
            parameters: select(parameters_of(&op.params()), &names),
            id,
        })
    };
    if !fs.config().control {
        let refusal = status(
            level::ERROR,
            "setParameters refused: this Foxglove port is read-only (start the server with --foxglove-control); nothing changed",
        );
        return [Some(refusal), id.map(|id| now(&fs.op, Some(id)))]
            .into_iter()
            .flatten()
            .collect();
    }
    let body = match patch_body(parameters) {
        Ok(b) => b,
        Err((field, rule)) => {
            let refusal = status(
                level::ERROR,
                format!("setParameters refused: {field}: {rule}; nothing changed"),
            );
            return [Some(refusal), id.map(|id| now(&fs.op, Some(id)))]
                .into_iter()
                .flatten()
                .collect();
        }
    };
    let permit = match permit(in_flight, "setParameters") {
        Ok(p) => p,
        Err(refusal) => return vec![refusal],
    };
    let (op, answers) = (fs.op.clone(), answers.clone());
    tokio::spawn(async move {
        let _permit = permit;
        let result = match body::parse(&body) {
            Ok(patch) => op.patch_params(&patch).await,
            Err(e) => Err(e),
        };
        if let Err(e) = &result {
            let refusal = status(
                level::ERROR,
                format!("setParameters refused: {e}; nothing changed"),
            );
            let _ = answers.send(refusal).await;
        }
        if let Some(id) = id {
            let _ = answers.send(now(&op, Some(id))).await;
        }
    });
    Vec::new()
}
