//! One Foxglove client: the server's info, channels and services on
//! connect, then its subscriptions from the hub and its requests.
//!
//! Three tasks share the socket, so that no stream can delay an e-stop
//! (DESIGN §8): the reader and the answerer run on the workers that
//! answer requests; the writer, which feeds the subscriptions, on the
//! streaming workers (see [`crate::streaming`]). An e-stop call is
//! pressed the moment the reader reads it, and its answer is sent by the
//! answerer, not queued behind the writer's turn on its busy workers. The
//! writer and the answerer take the socket's sending half in turn.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::body::Bytes;
use axum::extract::ws::{CloseFrame, Message, WebSocket};
use futures_util::stream::SplitSink;
use futures_util::{SinkExt, StreamExt};
use tandem_core::foxglove::channels::channels;
use tandem_core::foxglove::ws::{Advertised, Parameter, ServerMessage, level, message_data};
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::{Mutex, mpsc, watch};

use super::FoxgloveState;
use super::hub::HubBatch;
use super::requests::{IN_FLIGHT, InFlight, Wants, request, service_call, status, text};
use super::services;
use crate::telemetry::ClientSlot;

/// The socket's sending half, shared by the writer and the answerer.
type Sink = Arc<Mutex<SplitSink<WebSocket, Message>>>;

/// Answers waiting for the answerer: the reader's replies and the
/// answers of the tasks a session started.
const ANSWERS: usize = 16;

/// Queues `msgs` and flushes once, under the slot's stall bound; false
/// once the client is gone or evicted.
async fn send_all(tx: &Sink, slot: &ClientSlot, msgs: Vec<Message>) -> bool {
    let all = async {
        let mut tx = tx.lock().await;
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
/// This task is the reader; it starts the writer and the answerer, and
/// hands them the client's subscriptions (a watch) and its answers (a
/// bounded queue). Any of the three ending ends the others.
pub async fn run(socket: WebSocket, fs: FoxgloveState, slot: ClientSlot) {
    let (tx, mut incoming) = socket.split();
    let tx: Sink = Arc::new(Mutex::new(tx));
    let Some(hub) = fs.hub.upgrade().map(|tx| tx.subscribe()) else {
        let bye = CloseFrame {
            code: 1001,
            reason: "server shutting down".into(),
        };
        let _ = send_all(&tx, &slot, vec![Message::Close(Some(bye))]).await;
        return;
    };
    let (answer_tx, answers) = mpsc::channel::<Message>(ANSWERS);
    let (wants_tx, wants_rx) = watch::channel(Wants::default());
    // The hello goes out before any answer: the answerer starts after it.
    if !send_all(&tx, &slot, hello(&fs)).await {
        return;
    }
    let stall = fs.stats.clients.stall_limit();
    let mut answerer = tokio::spawn(answer(tx.clone(), answers, wants_rx.clone(), stall));
    let mut writer = fs
        .live
        .streaming
        .spawn(write(tx, hub, wants_rx, slot, fs.clone()));
    let in_flight: InFlight = Arc::new(tokio::sync::Semaphore::new(IN_FLIGHT));
    let mut wants = Wants::default();
    // A finished task's handle must not be awaited again.
    let (mut writer_done, mut answerer_done) = (false, false);
    loop {
        let replies: Vec<Message> = tokio::select! {
            _ = &mut writer => {
                writer_done = true;
                break;
            }
            _ = &mut answerer => {
                answerer_done = true;
                break;
            }
            msg = incoming.next() => match msg {
                None | Some(Err(_) | Ok(Message::Close(_))) => break,
                Some(Ok(Message::Text(t))) => {
                    let replies = request(t.as_str(), &mut wants, &fs, &answer_tx, &in_flight);
                    wants_tx.send_if_modified(|w| {
                        let changed = *w != wants;
                        if changed {
                            w.clone_from(&wants);
                        }
                        changed
                    });
                    replies
                }
                Some(Ok(Message::Binary(b))) => service_call(&b, &fs, &answer_tx, &in_flight).into_iter().collect(),
                Some(Ok(_)) => Vec::new(),
            },
        };
        // Never waits: a client that sends but does not read loses the
        // replies, not the reading of its next request (an e-stop).
        for reply in replies {
            let _ = answer_tx.try_send(reply);
        }
    }
    // Dropping the watch ends the writer and the answerer.
    drop(wants_tx);
    if !writer_done {
        let _ = writer.await;
    }
    if !answerer_done {
        let _ = answerer.await;
    }
}

/// The answerer: every queued answer, as soon as the socket is free,
/// each within the stall bound, until the reader has ended.
async fn answer(
    tx: Sink,
    mut answers: mpsc::Receiver<Message>,
    mut reader: watch::Receiver<Wants>,
    stall: Duration,
) {
    loop {
        let msg = tokio::select! {
            biased;
            msg = answers.recv() => match msg {
                Some(m) => m,
                None => break,
            },
            changed = reader.changed() => {
                if changed.is_err() {
                    break;
                }
                continue;
            }
        };
        let sent = tokio::time::timeout(stall, async {
            let mut tx = tx.lock().await;
            tx.send(msg).await
        })
        .await;
        if !matches!(sent, Ok(Ok(()))) {
            break;
        }
    }
}

/// The writer: the subscribed channels from the hub until the client is
/// gone or evicted, the reader has ended, or the server stops.
async fn write(
    tx: Sink,
    mut hub: tokio::sync::broadcast::Receiver<Arc<HubBatch>>,
    mut wants_rx: watch::Receiver<Wants>,
    slot: ClientSlot,
    fs: FoxgloveState,
) {
    let mut wants = Wants::default();
    let mut scratch = Vec::new();
    let mut lost_total = 0u64;
    loop {
        let out: Vec<Message> = tokio::select! {
            changed = wants_rx.changed() => {
                if changed.is_err() {
                    break;
                }
                wants.clone_from(&wants_rx.borrow_and_update());
                continue;
            }
            next = hub.recv() => match next {
                Ok(batch) => frames(&batch, &wants, &mut scratch),
                Err(RecvError::Lagged(n)) => {
                    lost_total += n;
                    fs.stats.lost_messages.fetch_add(n, Ordering::Relaxed);
                    vec![status(level::WARNING, format!(
                        "this client fell behind: {n} batches of messages lost ({lost_total} in all); the oldest go first"
                    ))]
                }
                Err(RecvError::Closed) => {
                    let bye = CloseFrame { code: 1001, reason: "server shutting down".into() };
                    let _ = send_all(&tx, &slot, vec![Message::Close(Some(bye))]).await;
                    break;
                }
            },
            () = slot.made_room() => break,
        };
        if !out.is_empty() && !send_all(&tx, &slot, out).await {
            break;
        }
    }
}

/// The server's info, channels and services: a session's first messages.
fn hello(fs: &FoxgloveState) -> Vec<Message> {
    let control = fs.config().control;
    let mut capabilities = vec!["parameters", "parametersSubscribe", "services"];
    capabilities.sort_unstable();
    let info = ServerMessage::ServerInfo {
        name: format!("tandem {}", env!("CARGO_PKG_VERSION")),
        capabilities,
        supported_encodings: vec!["json"],
        metadata: [
            ("backend".to_owned(), fs.live.backend.as_str().to_owned()),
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
    vec![
        text(&info),
        text(&ServerMessage::Advertise { channels }),
        text(&ServerMessage::AdvertiseServices {
            services: services::advertised(),
        }),
    ]
}
