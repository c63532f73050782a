//! `GET /ws/telemetry[?rate=N]`: a `hello`, then one message per batch of
//! consecutive ticks (≤ 20 ms each). Every client reads the shared bounded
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

use super::AppState;
use super::error::ApiError;
use super::origin;
use super::state_handler::wire_backend;
use crate::telemetry::{ClientSlot, Eviction, TelemetryBatch};

/// How long an evicted client's close frame may take: the client is not
/// reading, so it usually cannot be sent, and the socket is dropped anyway.
const CLOSE_GRACE: Duration = Duration::from_millis(100);

/// Query of the upgrade request.
#[derive(Debug, Deserialize)]
pub struct WsQuery {
    /// Records per second wanted (decimation); absent: every tick.
    pub rate: Option<f64>,
    /// The token (checked by the auth layer).
    #[allow(dead_code)]
    pub token: Option<String>,
}

/// The upgrade: 403 for a foreign `Origin`, 422 for a bad `rate`, 503 when
/// every slot is held by a client that still drains.
pub async fn telemetry(
    State(state): State<AppState>,
    Query(query): Query<WsQuery>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    if !origin::origin_allowed(&headers, &state.allowed_origins) {
        return Err(ApiError::Forbidden {
            message: "WebSocket upgrade refused: foreign Origin (allowed: none, this \
                      server's own, or [server] allowed_origins)"
                .to_owned(),
        });
    }
    let decimator = match query.rate {
        None => Decimator::FULL,
        Some(rate) => Decimator::for_rate(rate, state.period_s).ok_or_else(|| {
            ApiError::invalid("rate", "must be finite and > 0 (records per second)")
        })?,
    };
    let rx = state
        .telemetry
        .upgrade()
        .map(|tx| tx.subscribe())
        .ok_or(ApiError::Unavailable {
            message: "the control loop has stopped",
        })?;
    let params = state.board.applied_params().params;
    let hello = ServerMessage::Hello(Hello {
        schema_version: SCHEMA_VERSION,
        backend: wire_backend(state.backend),
        period_s: state.period_s,
        max_ticks_per_message: MAX_TICKS_PER_MESSAGE,
        decimate_every: decimator.every(),
        params,
    });
    let hello = serde_json::to_string(&hello).unwrap_or_default();
    // Last: a refused upgrade never costs another client its slot.
    let slot = state
        .clients
        .admit(crate::clock::now_ns())
        .map_err(|_| ApiError::Unavailable {
            message: "too many telemetry clients, all of them reading",
        })?;
    Ok(upgrade.on_upgrade(move |socket| client(socket, rx, decimator, hello.into(), slot, state)))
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
    decimator: Decimator,
    hello: Utf8Bytes,
    slot: ClientSlot,
    state: AppState,
) {
    let (mut tx, mut incoming) = socket.split();
    if !send(&mut tx, &slot, Message::Text(hello)).await {
        return;
    }
    let mut lost_total = 0;
    loop {
        tokio::select! {
            next = rx.recv() => {
                let text = match next {
                    Ok(batch) if decimator == Decimator::FULL => batch.json.clone(),
                    Ok(batch) => match encode_kept(&batch.records, decimator) {
                        Some(text) => text,
                        None => continue,
                    },
                    Err(RecvError::Lagged(n)) => {
                        lost_total += n;
                        state.lost_messages.fetch_add(n, Ordering::Relaxed);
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
