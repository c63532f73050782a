//! One Foxglove client: the server's info, channels and services on
//! connect, then its subscriptions from the hub and its requests. A
//! parameter set or service call waits for the loop's acknowledgement in
//! a task of its own, so a client's stream never stalls behind it; the
//! answers come back through the session.

use std::collections::BTreeSet;
use std::sync::atomic::Ordering;

use axum::body::Bytes;
use axum::extract::ws::{CloseFrame, Message, WebSocket};
use futures_util::stream::SplitSink;
use futures_util::{SinkExt, StreamExt};
use tandem_core::channels::{COUNT, channels};
use tandem_core::control::EstopSource;
use tandem_core::foxglove_ws::{
    Advertised, ClientMessage, Parameter, ServerMessage, level, message_data, parameters_of,
    parse_service_call, patch_body, select, service_response,
};
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::mpsc;

use super::FoxgloveState;
use super::hub::HubBatch;
use super::services::{self, Call, error_text};
use crate::api::actions;
use crate::telemetry::ClientSlot;

type Sink = SplitSink<WebSocket, Message>;

/// Answers of the tasks a session started.
const ANSWERS: usize = 16;
/// Parameter sets and service calls of one client awaiting the loop at
/// once; more are refused, so a flood of requests cannot pile up tasks.
pub const IN_FLIGHT: usize = 8;

/// A client's requests that wait for the loop: each holds a permit.
type InFlight = std::sync::Arc<tokio::sync::Semaphore>;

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
#[derive(Debug, Default)]
struct Wants {
    /// The client's subscription id per channel index.
    subs: [Option<u32>; COUNT],
    /// Parameter updates: every parameter, or these.
    all_params: bool,
    params: BTreeSet<String>,
}

fn text(m: &ServerMessage) -> Message {
    Message::Text(m.to_text().into())
}

fn status(level: u8, message: impl Into<String>) -> Message {
    text(&ServerMessage::Status {
        level,
        message: message.into(),
    })
}

/// Sends under the slot's stall bound; false once the client is gone.
async fn send(tx: &mut Sink, slot: &ClientSlot, msg: Message) -> bool {
    matches!(slot.send(tx.send(msg)).await, Ok(Ok(())))
}

/// Queues `msgs` and flushes once, under the stall bound.
async fn send_all(tx: &mut Sink, slot: &ClientSlot, msgs: Vec<Message>) -> bool {
    let all = async {
        for m in msgs {
            tx.feed(m).await?;
        }
        tx.flush().await
    };
    matches!(slot.send(all).await, Ok(Ok(())))
}

/// The frames of `batch` this client subscribed to.
fn frames(batch: &HubBatch, wants: &Wants, scratch: &mut Vec<u8>) -> Vec<Message> {
    let mut out = Vec::new();
    for m in &batch.messages {
        if let Some(sub) = wants.subs[m.channel] {
            message_data(sub, m.stamp_ns, &m.payload, scratch);
            out.push(Message::Binary(Bytes::copy_from_slice(scratch)));
        }
    }
    let updates: Vec<Parameter> = batch
        .params_changed
        .iter()
        .filter(|p| wants.all_params || wants.params.contains(&p.name))
        .cloned()
        .collect();
    if !updates.is_empty() {
        out.push(text(&ServerMessage::ParameterValues {
            parameters: updates,
            id: None,
        }));
    }
    out
}

/// Serves one client until it leaves, is evicted, or the server stops.
pub async fn run(socket: WebSocket, fs: FoxgloveState, slot: ClientSlot) {
    let (mut tx, mut incoming) = socket.split();
    let Some(mut hub) = fs.hub.upgrade().map(|tx| tx.subscribe()) else {
        let bye = CloseFrame {
            code: 1001,
            reason: "server shutting down".into(),
        };
        let _ = send(&mut tx, &slot, Message::Close(Some(bye))).await;
        return;
    };
    let control = fs.config().control;
    let mut capabilities = vec!["parameters", "parametersSubscribe", "services"];
    capabilities.sort_unstable();
    let info = ServerMessage::ServerInfo {
        name: format!("tandem {}", env!("CARGO_PKG_VERSION")),
        capabilities,
        supported_encodings: vec!["json"],
        metadata: [
            ("backend".to_owned(), fs.app.backend.as_str().to_owned()),
            (
                "control".to_owned(),
                if control {
                    "allowed"
                } else {
                    "read-only (e-stop only)"
                }
                .to_owned(),
            ),
        ]
        .into(),
        session_id: fs.session_id.clone(),
    };
    let channels = channels()
        .iter()
        .enumerate()
        .map(|(k, c)| Advertised::of(k, c))
        .collect();
    let hello = vec![
        text(&info),
        text(&ServerMessage::Advertise { channels }),
        text(&ServerMessage::AdvertiseServices {
            services: services::advertised(),
        }),
    ];
    if !send_all(&mut tx, &slot, hello).await {
        return;
    }
    let (answer_tx, mut answers) = mpsc::channel::<Message>(ANSWERS);
    let in_flight: InFlight = std::sync::Arc::new(tokio::sync::Semaphore::new(IN_FLIGHT));
    let mut wants = Wants::default();
    let mut scratch = Vec::new();
    let mut lost_total = 0u64;
    loop {
        let out: Vec<Message> = tokio::select! {
            next = hub.recv() => match next {
                Ok(batch) => frames(&batch, &wants, &mut scratch),
                Err(RecvError::Lagged(n)) => {
                    lost_total += n;
                    fs.app.foxglove.lost_messages.fetch_add(n, Ordering::Relaxed);
                    vec![status(level::WARNING, format!(
                        "this client fell behind: {n} batches of messages lost ({lost_total} in all); the oldest go first"
                    ))]
                }
                Err(RecvError::Closed) => {
                    let bye = CloseFrame { code: 1001, reason: "server shutting down".into() };
                    let _ = send(&mut tx, &slot, Message::Close(Some(bye))).await;
                    break;
                }
            },
            Some(answer) = answers.recv() => vec![answer],
            msg = incoming.next() => match msg {
                None | Some(Err(_) | Ok(Message::Close(_))) => break,
                Some(Ok(Message::Text(t))) => request(t.as_str(), &mut wants, &fs, &answer_tx, &in_flight),
                Some(Ok(Message::Binary(b))) => vec![service_call(&b, &fs, &answer_tx, &in_flight)].into_iter().flatten().collect(),
                Some(Ok(_)) => Vec::new(),
            },
            () = slot.made_room() => break,
        };
        if !out.is_empty() && !send_all(&mut tx, &slot, out).await {
            break;
        }
    }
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
fn service_call(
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
    let (state, answers) = (fs.app.clone(), answers.clone());
    match services::resolve(service_id, call.encoding, fs.config().control) {
        Err(why) => fail(why),
        // The e-stop is pressed now, whatever this client has pending;
        // only its confirmation waits (DESIGN §8: never refused).
        Ok(Call::Estop) => {
            let press = actions::press_estop(&state, EstopSource::Foxglove);
            let permit = in_flight.clone().try_acquire_owned().ok();
            tokio::spawn(async move {
                let result = services::confirm_estop(&state, press).await;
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
                let result = services::run(&state, name, action, body).await;
                let _ = answers.send(answer_of(service_id, call_id, result)).await;
                drop(permit);
            });
            None
        }
    }
}

/// A JSON request; what to send back now.
fn request(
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
    let current = || parameters_of(&fs.app.board.applied_params().params);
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
    let now = move |state: &crate::api::AppState, id: Option<String>| {
        text(&ServerMessage::ParameterValues {
            parameters: select(parameters_of(&state.board.applied_params().params), &names),
            id,
        })
    };
    if !fs.config().control {
        let refusal = status(
            level::ERROR,
            "setParameters refused: this Foxglove port is read-only (start the server with --foxglove-control); nothing changed",
        );
        return [Some(refusal), id.map(|id| now(&fs.app, Some(id)))]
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
            return [Some(refusal), id.map(|id| now(&fs.app, Some(id)))]
                .into_iter()
                .flatten()
                .collect();
        }
    };
    let permit = match permit(in_flight, "setParameters") {
        Ok(p) => p,
        Err(refusal) => return vec![refusal],
    };
    let (state, answers) = (fs.app.clone(), answers.clone());
    tokio::spawn(async move {
        let _permit = permit;
        let result = actions::patch_params(&state, body).await;
        if let Err(e) = &result {
            let refusal = status(
                level::ERROR,
                format!("setParameters refused: {}; nothing changed", error_text(e)),
            );
            let _ = answers.send(refusal).await;
        }
        if let Some(id) = id {
            let _ = answers.send(now(&state, Some(id))).await;
        }
    });
    Vec::new()
}
