//! The clients of `tandem bench flood`: idle TCP connections, WebSocket
//! telemetry clients that never read, slow clients trickling a request
//! head, and the timed e-stop requests. Loopback only, every wait bounded.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use futures_util::future::join_all;
use tokio::io::AsyncWriteExt;
use tokio::sync::watch;

/// Connects (and the e-stop's whole exchange) give up after this.
pub const CLIENT_TIMEOUT: Duration = Duration::from_secs(2);

/// Connections opened at once.
const CHUNK: usize = 128;

/// `n` TCP connections that never send a byte; the ones that opened.
pub async fn open_idle(addr: SocketAddr, n: usize) -> Vec<tokio::net::TcpStream> {
    let mut open = Vec::with_capacity(n);
    let mut left = n;
    while left > 0 {
        let k = left.min(CHUNK);
        left -= k;
        let tries = (0..k)
            .map(|_| tokio::time::timeout(CLIENT_TIMEOUT, tokio::net::TcpStream::connect(addr)));
        open.extend(join_all(tries).await.into_iter().flatten().flatten());
    }
    open
}

/// A telemetry client that never reads.
pub type Websocket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// `n` telemetry WebSockets (with the token) that are never read; the
/// ones the server accepted.
pub async fn open_websockets(addr: SocketAddr, token: &str, n: usize) -> Vec<Websocket> {
    let url = format!("ws://{addr}/ws/telemetry?token={token}");
    let mut open = Vec::with_capacity(n);
    let mut left = n;
    while left > 0 {
        let k = left.min(CHUNK / 4);
        left -= k;
        let tries = (0..k).map(|_| {
            tokio::time::timeout(
                CLIENT_TIMEOUT,
                tokio_tungstenite::connect_async(url.as_str()),
            )
        });
        open.extend(
            join_all(tries)
                .await
                .into_iter()
                .flatten()
                .flatten()
                .map(|(ws, _)| ws),
        );
    }
    open
}

/// The head the slow clients send, one byte at a time.
const SLOW_HEAD: &[u8] = b"GET /api/health HTTP/1.1\r\nHost: flood\r\nX-Padding: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\r\n\r\n";

/// Every this long each slow client sends its next byte.
pub const SLOW_BYTE_EVERY: Duration = Duration::from_millis(100);

/// `n` slow clients (slowloris) until `stop`: each sends one byte of a
/// request head every [`SLOW_BYTE_EVERY`], and reconnects when the
/// server closed it. Returns how many times they had to reconnect.
pub async fn run_slow(addr: SocketAddr, n: usize, mut stop: watch::Receiver<bool>) -> u64 {
    let mut conns: Vec<(Option<tokio::net::TcpStream>, usize)> =
        (0..n).map(|_| (None, 0)).collect();
    let mut reconnects = 0;
    let mut tick = tokio::time::interval(SLOW_BYTE_EVERY);
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            _ = tick.tick() => {}
        }
        for (conn, at) in &mut conns {
            if *stop.borrow() {
                break;
            }
            if conn.is_none() {
                *conn = tokio::time::timeout(CLIENT_TIMEOUT, tokio::net::TcpStream::connect(addr))
                    .await
                    .ok()
                    .and_then(Result::ok);
                *at = 0;
            }
            let Some(tcp) = conn else { continue };
            // Never the last byte: the head stays incomplete.
            let byte = SLOW_HEAD[*at % (SLOW_HEAD.len() - 1)];
            let sent =
                tokio::time::timeout(Duration::from_millis(50), tcp.write_all(&[byte])).await;
            if matches!(sent, Ok(Ok(()))) {
                *at += 1;
            } else {
                *conn = None;
                reconnects += 1;
            }
        }
    }
    reconnects
}

/// One HTTP/1.0 exchange on a fresh connection (as a browser's e-stop
/// after its pooled connection was closed): status and body, or `None`
/// when it did not complete within [`CLIENT_TIMEOUT`].
#[must_use]
pub fn exchange(addr: SocketAddr, method: &str, path: &str, token: &str) -> Option<(u16, Vec<u8>)> {
    let deadline = Instant::now() + CLIENT_TIMEOUT;
    let mut s = TcpStream::connect_timeout(&addr, CLIENT_TIMEOUT).ok()?;
    let _ = s.set_nodelay(true);
    let head = format!(
        "{method} {path} HTTP/1.0\r\nHost: {addr}\r\nAuthorization: Bearer {token}\r\nContent-Length: 0\r\n\r\n"
    );
    s.set_write_timeout(Some(CLIENT_TIMEOUT)).ok()?;
    s.write_all(head.as_bytes()).ok()?;
    let mut raw = Vec::new();
    let mut buf = [0u8; 8192];
    loop {
        let left = deadline.checked_duration_since(Instant::now())?;
        s.set_read_timeout(Some(left.max(Duration::from_millis(1))))
            .ok()?;
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => raw.extend_from_slice(&buf[..n]),
            Err(_) => return None,
        }
    }
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n")?;
    let status = std::str::from_utf8(&raw[..split])
        .ok()?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some((status, raw.split_off(split + 4)))
}

/// One timed e-stop: (answered 200, seconds from connect to the last byte).
#[must_use]
pub fn timed_estop(addr: SocketAddr, token: &str) -> (bool, f64) {
    let t0 = Instant::now();
    let answer = exchange(addr, "POST", "/api/control/estop", token);
    (matches!(answer, Some((200, _))), t0.elapsed().as_secs_f64())
}
