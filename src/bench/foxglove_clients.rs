//! The Foxglove clients of `tandem bench loop --foxglove-clients N`: each
//! offers `foxglove.sdk.v1`, subscribes to every advertised channel (as
//! Foxglove's own app does with a layout open) and measures, for every
//! `/control/command` message, its receive time minus its tick's grid
//! time: the tick-to-Foxglove-client latency, beside the dashboard
//! clients' tick-to-client latency.

use futures_util::{SinkExt, StreamExt};
use tandem_core::loop_stats::DurationHistogram;
use tandem_server::clock;
use tokio::sync::watch;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

/// What one client measured.
pub struct FoxgloveResult {
    /// Tick-to-client latency of `/control/command` messages.
    pub latency: Box<DurationHistogram>,
    /// Status messages of lost batches.
    pub lag_notes: u64,
}

/// The `seq` of a `/control/command` payload, by a plain scan (the
/// clients share the server's two cores, so they stay cheap).
fn seq_of(payload: &[u8]) -> Option<u64> {
    let text = std::str::from_utf8(payload).ok()?;
    let rest = text.split("\"seq\":").nth(1)?;
    let end = rest
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(rest.len());
    rest[..end].parse().ok()
}

/// A client socket.
pub type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// A session on the Foxglove port `url`, offering `foxglove.sdk.v1`.
///
/// # Errors
/// The URL, or the connection or upgrade failed.
pub async fn connect(url: &str) -> Result<Ws, tokio_tungstenite::tungstenite::Error> {
    let mut request = url.into_client_request()?;
    request.headers_mut().insert(
        "sec-websocket-protocol",
        tokio_tungstenite::tungstenite::http::HeaderValue::from_static("foxglove.sdk.v1"),
    );
    Ok(tokio_tungstenite::connect_async(request).await?.0)
}

/// One client until `stop`.
pub async fn client(
    url: String,
    epoch_ns: u64,
    period_ns: u64,
    mut stop: watch::Receiver<bool>,
) -> Option<FoxgloveResult> {
    let mut ws = connect(&url).await.ok()?;
    let mut out = FoxgloveResult {
        latency: Box::default(),
        lag_notes: 0,
    };
    // The subscription id of /control/command is its channel id.
    let mut command_sub = None;
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            msg = ws.next() => match msg {
                Some(Ok(Message::Binary(b))) => {
                    let now = clock::now_ns();
                    if b.len() > 13 && b[0] == 1 && Some(u32::from_le_bytes([b[1], b[2], b[3], b[4]])) == command_sub
                        && let Some(seq) = seq_of(&b[13..])
                    {
                        out.latency.record(now.saturating_sub(epoch_ns + seq * period_ns));
                    }
                }
                Some(Ok(Message::Text(t))) => {
                    let Ok(v) = serde_json::from_str::<serde_json::Value>(t.as_str()) else { continue };
                    if v["op"] == "advertise" {
                        let channels = v["channels"].as_array().cloned().unwrap_or_default();
                        command_sub = channels
                            .iter()
                            .find(|c| c["topic"] == "/control/command")
                            .and_then(|c| c["id"].as_u64())
                            .and_then(|id| u32::try_from(id).ok());
                        let subs: Vec<serde_json::Value> = channels
                            .iter()
                            .map(|c| serde_json::json!({"id": c["id"], "channelId": c["id"]}))
                            .collect();
                        let sub = serde_json::json!({"op": "subscribe", "subscriptions": subs});
                        ws.send(Message::Text(sub.to_string().into())).await.ok()?;
                    } else if v["op"] == "status" && v["level"] == 1 {
                        out.lag_notes += 1;
                    }
                }
                Some(Ok(_)) => {}
                _ => break,
            },
        }
    }
    let _ = ws.close(None).await;
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seq_scan_reads_the_command_channel() {
        let r = tandem_core::telemetry::TelemetryRecord {
            seq: 4711,
            ..Default::default()
        };
        let mut out: [Vec<u8>; 5] = Default::default();
        tandem_core::foxglove::channels::signals::encode_record(&r, 1.0, &mut out);
        assert_eq!(seq_of(&out[0]), Some(4711));
        assert_eq!(seq_of(b"{}"), None);
    }
}
