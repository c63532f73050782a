//! `GET /ws/telemetry[?rate=N]`: a `hello`, then one message per batch of
//! consecutive ticks (≤ 20 ms each). Every client reads the shared bounded
//! broadcast at its own pace: one that falls behind loses the oldest
//! messages, is told how many (`lagged`), and slows nobody else.

use std::sync::Arc;
use std::sync::atomic::Ordering;

use axum::extract::ws::{CloseFrame, Message, Utf8Bytes, WebSocket, WebSocketUpgrade};
use axum::extract::{Query, State};
use axum::response::Response;
use futures_util::{SinkExt, StreamExt};
use serde::{Deserialize, Serialize};
use tandem_core::params::Params;
use tandem_core::telemetry::{Decimator, MAX_TICKS_PER_MESSAGE, SCHEMA_VERSION, TelemetryRecord};
use tokio::sync::broadcast::{self, error::RecvError};

use super::AppState;
use super::error::ApiError;
use crate::backend::BackendKind;
use crate::telemetry::TelemetryBatch;

/// Query of the upgrade request.
#[derive(Debug, Deserialize)]
pub struct WsQuery {
    /// Records per second wanted (decimation); absent: every tick.
    pub rate: Option<f64>,
    /// The token (checked by the auth layer).
    #[allow(dead_code)]
    pub token: Option<String>,
}

#[derive(Serialize)]
struct Hello {
    #[serde(rename = "type")]
    kind: &'static str,
    schema_version: u32,
    backend: BackendKind,
    period_s: f64,
    max_ticks_per_message: usize,
    decimate_every: u64,
    params: Params,
}

#[derive(Serialize)]
struct Lagged {
    #[serde(rename = "type")]
    kind: &'static str,
    lost_messages: u64,
    lost_messages_total: u64,
}

/// Frees the client's slot when its task ends.
struct Slot(AppState);

impl Drop for Slot {
    fn drop(&mut self) {
        self.0.clients.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The upgrade.
pub async fn telemetry(
    State(state): State<AppState>,
    Query(query): Query<WsQuery>,
    upgrade: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    let decimator = match query.rate {
        None => Decimator::FULL,
        Some(rate) => Decimator::for_rate(rate, state.period_s).ok_or_else(|| {
            ApiError::invalid("rate", "must be finite and > 0 (records per second)")
        })?,
    };
    if state.clients.fetch_add(1, Ordering::Relaxed) >= state.max_clients {
        state.clients.fetch_sub(1, Ordering::Relaxed);
        return Err(ApiError::Unavailable {
            message: "too many telemetry clients",
        });
    }
    let slot = Slot(state.clone());
    let rx = state
        .telemetry
        .upgrade()
        .map(|tx| tx.subscribe())
        .ok_or(ApiError::Unavailable {
            message: "the control loop has stopped",
        })?;
    let params = state.params.lock().map(|p| *p).unwrap_or_default();
    let hello = Hello {
        kind: "hello",
        schema_version: SCHEMA_VERSION,
        backend: state.backend,
        period_s: state.period_s,
        max_ticks_per_message: MAX_TICKS_PER_MESSAGE,
        decimate_every: decimator.every(),
        params,
    };
    let hello = serde_json::to_string(&hello).unwrap_or_default();
    Ok(upgrade.on_upgrade(move |socket| client(socket, rx, decimator, hello.into(), slot)))
}

fn encode_kept(records: &[TelemetryRecord], decimator: Decimator) -> Option<Utf8Bytes> {
    let kept: Vec<TelemetryRecord> = records
        .iter()
        .filter(|r| decimator.keeps(r.seq))
        .copied()
        .collect();
    (!kept.is_empty()).then(|| TelemetryBatch::encode(&kept))
}

async fn client(
    socket: WebSocket,
    mut rx: broadcast::Receiver<Arc<TelemetryBatch>>,
    decimator: Decimator,
    hello: Utf8Bytes,
    slot: Slot,
) {
    let state = &slot.0;
    let (mut tx, mut incoming) = socket.split();
    if tx.send(Message::Text(hello)).await.is_err() {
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
                        let note = Lagged { kind: "lagged", lost_messages: n, lost_messages_total: lost_total };
                        serde_json::to_string(&note).unwrap_or_default().into()
                    }
                    Err(RecvError::Closed) => {
                        let bye = CloseFrame { code: 1001, reason: "server shutting down".into() };
                        let _ = tx.send(Message::Close(Some(bye))).await;
                        break;
                    }
                };
                if tx.send(Message::Text(text)).await.is_err() {
                    break;
                }
            }
            msg = incoming.next() => match msg {
                None | Some(Err(_) | Ok(Message::Close(_))) => break,
                Some(Ok(_)) => {}
            },
        }
    }
}
