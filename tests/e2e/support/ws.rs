//! The telemetry WebSocket for the end-to-end tests (tokio-tungstenite).

use std::time::{Duration, Instant};

use futures_util::StreamExt;
use serde_json::Value;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;

/// A client socket.
pub type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Connects to `url` and returns the socket after checking the hello.
pub async fn connect(url: &str) -> (Ws, Value) {
    let (mut ws, _) = tokio_tungstenite::connect_async(url)
        .await
        .expect("ws connect");
    let hello = next_json(&mut ws).await.expect("hello");
    assert_eq!(hello["type"], "hello", "{hello}");
    (ws, hello)
}

/// A session on the Foxglove port `url`, offering `subprotocol`: `Err`
/// with the HTTP status when the port refuses the upgrade.
pub async fn foxglove(url: &str, subprotocol: &str) -> Result<Ws, u16> {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let mut request = url.into_client_request().expect("request");
    request.headers_mut().insert(
        "sec-websocket-protocol",
        subprotocol.parse().expect("header"),
    );
    match tokio_tungstenite::connect_async(request).await {
        Ok((ws, _)) => Ok(ws),
        Err(tokio_tungstenite::tungstenite::Error::Http(r)) => Err(r.status().as_u16()),
        Err(e) => panic!("Foxglove upgrade: {e}"),
    }
}

/// Reads a Foxglove session up to its `advertise`: the channels.
pub async fn advertised(ws: &mut Ws) -> Vec<Value> {
    loop {
        let Some(Ok(Message::Text(t))) = ws.next().await else {
            continue;
        };
        let v: Value = serde_json::from_str(t.as_str()).expect("JSON");
        if v["op"] == "advertise" {
            return v["channels"].as_array().cloned().expect("channels");
        }
    }
}

/// The next text message as JSON; `None` after 5 s of silence, a close or
/// an error.
pub async fn next_json(ws: &mut Ws) -> Option<Value> {
    loop {
        match tokio::time::timeout(Duration::from_secs(5), ws.next())
            .await
            .ok()??
        {
            Ok(Message::Text(t)) => return serde_json::from_str(t.as_str()).ok(),
            Ok(Message::Close(_)) | Err(_) => return None,
            Ok(_) => {}
        }
    }
}

/// Reads records until `pred` holds for one (panics after `within`);
/// returns every record read.
pub async fn records_until(
    ws: &mut Ws,
    within: Duration,
    mut pred: impl FnMut(&Value) -> bool,
) -> Vec<Value> {
    let start = Instant::now();
    let mut seen = Vec::new();
    while start.elapsed() < within {
        let Some(msg) = next_json(ws).await else {
            break;
        };
        for r in msg["records"].as_array().into_iter().flatten() {
            seen.push(r.clone());
            if pred(r) {
                return seen;
            }
        }
    }
    panic!(
        "condition not met within {within:?}; last record {:?}",
        seen.last()
    );
}

/// Reads records for `duration`.
pub async fn records_for(ws: &mut Ws, duration: Duration) -> Vec<Value> {
    let end = Instant::now() + duration;
    let mut seen = Vec::new();
    while Instant::now() < end {
        let Some(msg) = next_json(ws).await else {
            break;
        };
        seen.extend(msg["records"].as_array().into_iter().flatten().cloned());
    }
    seen
}

/// Reads records until the server closes the socket (or 5 s of silence):
/// what it sent before it went away.
pub async fn records_to_close(ws: &mut Ws) -> Vec<Value> {
    let mut seen = Vec::new();
    while let Some(msg) = next_json(ws).await {
        seen.extend(msg["records"].as_array().into_iter().flatten().cloned());
    }
    seen
}

/// How many of the last records command exactly zero velocity.
#[must_use]
pub fn trailing_zero_velocity(records: &[Value]) -> usize {
    records
        .iter()
        .rev()
        .take_while(|r| r["v"] == serde_json::json!([0.0, 0.0, 0.0]))
        .count()
}

/// The status line of a raw WebSocket upgrade request of `path` with these
/// extra headers (each ending in `\r\n`), for the handshake's own checks.
pub async fn upgrade_status(addr: &str, path: &str, extra: &str) -> String {
    let mut tcp = tokio::net::TcpStream::connect(addr).await.expect("connect");
    let request = format!(
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n\
         Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n{extra}\r\n"
    );
    tcp.write_all(request.as_bytes()).await.expect("write");
    let mut buf = vec![0; 512];
    let n = tokio::time::timeout(Duration::from_secs(5), tcp.read(&mut buf))
        .await
        .expect("an answer")
        .expect("read");
    String::from_utf8_lossy(&buf[..n])
        .lines()
        .next()
        .unwrap_or_default()
        .to_owned()
}
