//! `GET /ws/telemetry[?rate=N][&batch_ms=M]`: a `hello`, then one message
//! per batch of consecutive ticks (≤ 20 ms each). With `batch_ms` the
//! client's messages are gathered for that long (1–20 ms) and sent as one:
//! fewer, larger messages for a client whose every message costs it (a
//! browser page: each message is an event on its main thread), the same
//! records in the same order. Every client reads the shared bounded
//! broadcast at its own pace: one that falls behind loses the oldest
//! messages, is told how many (`lagged`), and slows nobody else. One that
//! stops reading altogether — a send to it waits longer than
//! `telemetry.evict_after_ms` — is evicted and counted, and when every slot
//! is taken the client stalled longest makes room for a new one (see
//! [`crate::telemetry::ClientRegistry`]), so a dead or hostile client
//! cannot lock the operator's dashboard out. Upgrades from a foreign
//! `Origin` are refused with 403 (see `super::origin`).

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::extract::ws::{CloseFrame, Message, Utf8Bytes, WebSocket, WebSocketUpgrade};
use axum::extract::{Query, State};
use axum::http::HeaderMap;
use axum::response::Response;
use futures_util::stream::SplitSink;
use futures_util::{SinkExt, StreamExt};
use serde::Deserialize;
use tandem_core::protocol::ws::{Hello, Lagged, ServerMessage};
use tandem_core::telemetry::{Decimator, MAX_TICKS_PER_MESSAGE, SCHEMA_VERSION, TelemetryRecord};
use tokio::sync::broadcast::{self, error::RecvError};

use super::error::ApiError;
use super::state::Sockets;
use super::state_handler::wire_backend;
use crate::live::Live;
use crate::origin;
use crate::telemetry::{ClientSlot, Eviction, TelemetryBatch};

/// How long an evicted client's close frame may take: the client is not
/// reading, so it usually cannot be sent, and the socket is dropped anyway.
const CLOSE_GRACE: Duration = Duration::from_millis(100);

/// Query of the upgrade request.
#[derive(Debug, Deserialize)]
pub struct WsQuery {
    /// Records per second wanted (decimation); absent: every tick.
    pub rate: Option<f64>,
    /// Gather this many ms of records into one message (1–20); absent:
    /// one message per pump flush.
    pub batch_ms: Option<u64>,
    /// The token (checked by the auth layer).
    #[allow(dead_code)]
    pub token: Option<String>,
}

/// The upgrade: 403 for a foreign `Origin`, 422 for a bad `rate`, 503 when
/// every slot is held by a client that still drains.
pub async fn telemetry(
    State(live): State<Arc<Live>>,
    State(sockets): State<Arc<Sockets>>,
    Query(query): Query<WsQuery>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    if !origin::origin_allowed(&headers, &live.allowed_origins) {
        return Err(ApiError::Forbidden {
            message: "WebSocket upgrade refused: foreign Origin (allowed: none, this \
                      server's own, or [server] allowed_origins)"
                .to_owned(),
        });
    }
    let decimator = match query.rate {
        None => Decimator::FULL,
        Some(rate) => Decimator::for_rate(rate, live.period_s).ok_or_else(|| {
            ApiError::invalid("rate", "must be finite and > 0 (records per second)")
        })?,
    };
    let gather = match query.batch_ms {
        None => None,
        Some(ms @ 1..=20) => Some(Duration::from_millis(ms)),
        Some(_) => return Err(ApiError::invalid("batch_ms", "must be within 1..=20 (ms)")),
    };
    let rx = live
        .telemetry
        .upgrade()
        .map(|tx| tx.subscribe())
        .ok_or(ApiError::Unavailable {
            message: "the control loop has stopped",
        })?;
    let params = live.board.applied_params().params;
    let hello = ServerMessage::Hello(Hello {
        schema_version: SCHEMA_VERSION,
        backend: wire_backend(live.backend),
        period_s: live.period_s,
        max_ticks_per_message: MAX_TICKS_PER_MESSAGE,
        decimate_every: decimator.every(),
        params,
    });
    let hello = serde_json::to_string(&hello).unwrap_or_default();
    // Last: a refused upgrade never costs another client its slot.
    let slot =
        sockets
            .clients
            .admit(crate::clock::now_ns())
            .map_err(|_| ApiError::Unavailable {
                message: "too many telemetry clients, all of them reading",
            })?;
    let how = Delivery { decimator, gather };
    // The stream runs on the streaming workers, so no number of readers
    // delays a request (an e-stop) on the workers that answer them.
    let streaming = live.streaming.clone();
    Ok(upgrade.on_upgrade(move |socket| async move {
        streaming.spawn(client(socket, rx, how, hello.into(), slot, sockets));
    }))
}

/// What a client asked of its stream.
#[derive(Debug, Clone, Copy)]
struct Delivery {
    decimator: Decimator,
    /// Gather records this long into one message.
    gather: Option<Duration>,
}

fn encode_kept(records: &[TelemetryRecord], decimator: Decimator) -> Option<Utf8Bytes> {
    let kept: Vec<TelemetryRecord> = records
        .iter()
        .filter(|r| decimator.keeps(r.seq))
        .copied()
        .collect();
    (!kept.is_empty()).then(|| TelemetryBatch::encode(&kept))
}

type Sink = SplitSink<WebSocket, Message>;

/// Sends `msg` under the slot's stall bound; false once the client is gone
/// or evicted (an evicted client gets a close frame if it still takes one).
async fn send(tx: &mut Sink, slot: &ClientSlot, msg: Message) -> bool {
    match slot.send(tx.send(msg)).await {
        Ok(sent) => sent.is_ok(),
        Err(why) => {
            let reason = match why {
                Eviction::Stalled => "evicted: not reading",
                Eviction::MadeRoom => "evicted: not reading, slot given to a new client",
            };
            let bye = CloseFrame {
                code: 1008,
                reason: reason.into(),
            };
            let close = tx.send(Message::Close(Some(bye)));
            let _ = tokio::time::timeout(CLOSE_GRACE, close).await;
            false
        }
    }
}

async fn client(
    socket: WebSocket,
    mut rx: broadcast::Receiver<Arc<TelemetryBatch>>,
    how: Delivery,
    hello: Utf8Bytes,
    slot: ClientSlot,
    sockets: Arc<Sockets>,
) {
    let decimator = how.decimator;
    let (mut tx, mut incoming) = socket.split();
    if !send(&mut tx, &slot, Message::Text(hello)).await {
        return;
    }
    let mut lost_total = 0;
    loop {
        tokio::select! {
            next = rx.recv() => {
                let text = match next {
                    Ok(batch) if how.gather.is_some() => {
                        let gather = how.gather.unwrap_or_default();
                        let (texts, after) = gathered(&mut rx, &batch, decimator, gather).await;
                        for text in texts {
                            if !send(&mut tx, &slot, Message::Text(text)).await {
                                return;
                            }
                        }
                        match after {
                            // A loss or the end met while gathering: told next.
                            Some(e) => match e {
                                RecvError::Lagged(n) => {
                                    lost_total += n;
                                    sockets.lost_messages.fetch_add(n, Ordering::Relaxed);
                                    let note = ServerMessage::Lagged(Lagged { lost_messages: n, lost_messages_total: lost_total });
                                    serde_json::to_string(&note).unwrap_or_default().into()
                                }
                                RecvError::Closed => {
                                    let bye = CloseFrame { code: 1001, reason: "server shutting down".into() };
                                    let _ = send(&mut tx, &slot, Message::Close(Some(bye))).await;
                                    break;
                                }
                            },
                            None => continue,
                        }
                    }
                    Ok(batch) if decimator == Decimator::FULL => batch.json.clone(),
                    Ok(batch) => match encode_kept(&batch.records, decimator) {
                        Some(text) => text,
                        None => continue,
                    },
                    Err(RecvError::Lagged(n)) => {
                        lost_total += n;
                        sockets.lost_messages.fetch_add(n, Ordering::Relaxed);
                        let note = ServerMessage::Lagged(Lagged { lost_messages: n, lost_messages_total: lost_total });
                        serde_json::to_string(&note).unwrap_or_default().into()
                    }
                    Err(RecvError::Closed) => {
                        let bye = CloseFrame { code: 1001, reason: "server shutting down".into() };
                        let _ = send(&mut tx, &slot, Message::Close(Some(bye))).await;
                        break;
                    }
                };
                if !send(&mut tx, &slot, Message::Text(text)).await {
                    break;
                }
            }
            msg = incoming.next() => match msg {
                None | Some(Err(_) | Ok(Message::Close(_))) => break,
                Some(Ok(_)) => {}
            },
            () = slot.made_room() => break,
        }
    }
}

/// Gathers `first` and every batch that arrives within `gather` of it
/// (kept by the decimator), encoded as messages of consecutive ticks (at
/// most [`MAX_TICKS_PER_MESSAGE`] each, split at gaps, as the pump splits
/// them). A loss or the end met on the way stops the gathering and is
/// returned, to be told after the messages.
async fn gathered(
    rx: &mut broadcast::Receiver<Arc<TelemetryBatch>>,
    first: &TelemetryBatch,
    decimator: Decimator,
    gather: Duration,
) -> (Vec<Utf8Bytes>, Option<RecvError>) {
    let deadline = tokio::time::Instant::now() + gather;
    let mut records: Vec<TelemetryRecord> = first.records.to_vec();
    let mut stopped = None;
    while records.len() < MAX_TICKS_PER_MESSAGE {
        match tokio::time::timeout_at(deadline, rx.recv()).await {
            Ok(Ok(batch)) => records.extend_from_slice(&batch.records),
            Ok(Err(e)) => {
                stopped = Some(e);
                break;
            }
            Err(_) => break, // gathered long enough
        }
    }
    records.retain(|r| decimator.keeps(r.seq));
    let texts = tandem_core::telemetry::batches(&records)
        .map(TelemetryBatch::encode)
        .collect();
    (texts, stopped)
}
