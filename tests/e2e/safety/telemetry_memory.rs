//! Regression tests: WebSocket
//! clients that never read are evicted and counted, and cannot lock the
//! operator's dashboard out; a long run's CSV download does not grow the
//! server's memory; an upgrade from a foreign `Origin` is refused.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::http::HeaderValue;

use crate::support::served::{Served, TOKEN};
use crate::support::ws::{next_json, records_until};

/// The default `telemetry.max_clients`.
const MAX_CLIENTS: usize = 256;

/// A telemetry client that completes the upgrade and never reads again.
/// Its buffers are made small — a tiny receive buffer, and a 536-byte MSS
/// so the server sizes its send buffer for small segments (on loopback,
/// with a 64 KiB MSS, that is ~2.6 MB, ten seconds of telemetry) — so the
/// server's sends to it block after a few tens of KiB, as they would on a
/// LAN after a few hundred.
type Deaf = tokio_tungstenite::WebSocketStream<tokio::net::TcpStream>;

async fn deaf_client(served: &Served) -> Deaf {
    let addr: std::net::SocketAddr = served.addr.parse().expect("socket address");
    let socket =
        socket2::Socket::new(socket2::Domain::IPV4, socket2::Type::STREAM, None).expect("socket");
    socket.set_recv_buffer_size(2048).expect("SO_RCVBUF");
    socket.set_tcp_mss(536).expect("TCP_MAXSEG");
    socket.connect(&addr.into()).expect("connect");
    socket.set_nonblocking(true).expect("non-blocking");
    let stream = tokio::net::TcpStream::from_std(socket.into()).expect("tokio stream");
    let (ws, _) = tokio_tungstenite::client_async(served.ws_url(""), stream)
        .await
        .expect("upgrade of a client that will not read");
    ws
}

/// `telemetry` of `GET /api/state`.
async fn fan_out(served: &Served) -> Value {
    let (status, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(status, 200, "{state}");
    state["telemetry"].clone()
}

/// Waits up to `within` for the fan-out to satisfy `done`; the last seen.
async fn fan_out_until(served: &Served, within: Duration, done: impl Fn(&Value) -> bool) -> Value {
    let start = Instant::now();
    loop {
        let t = fan_out(served).await;
        if done(&t) || start.elapsed() > within {
            return t;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A dashboard connects (no 503) and receives telemetry records.
async fn operator_gets_records(served: &Served) {
    let (mut ws, _) = tokio_tungstenite::connect_async(served.ws_url(""))
        .await
        .map_err(|e| format!("{e}"))
        .expect("the operator's dashboard connects while deaf clients hold every slot");
    let hello = next_json(&mut ws).await.expect("hello");
    assert_eq!(hello["type"], "hello", "{hello}");
    let records = records_until(&mut ws, Duration::from_secs(5), |_| true).await;
    assert!(!records.is_empty(), "the operator receives records");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn clients_that_never_read_are_evicted_within_the_bound_and_counted() {
    let served = Served::start();
    let mut deaf = Vec::with_capacity(MAX_CLIENTS);
    for _ in 0..MAX_CLIENTS {
        deaf.push(deaf_client(&served).await);
    }
    let all_connected = Instant::now();
    // Default bound: a send blocked for 2 s evicts. Every deaf client's
    // buffers fill within a fraction of a second of its connecting.
    let t = fan_out_until(&served, Duration::from_secs(10), |t| t["clients"] == 0).await;
    assert_eq!(t["clients"], 0, "every deaf client evicted: {t}");
    assert!(
        all_connected.elapsed() < Duration::from_secs(10),
        "evicted within the bound (2 s) plus the time to fill their buffers"
    );
    assert!(
        t["evicted"].as_u64().expect("evicted counted") >= MAX_CLIENTS as u64,
        "{t}"
    );
    operator_gets_records(&served).await;
    drop(deaf);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_every_slot_held_by_a_deaf_client_the_operator_still_connects() {
    let served = Served::start();
    let mut deaf = Vec::with_capacity(MAX_CLIENTS);
    for _ in 0..MAX_CLIENTS {
        deaf.push(deaf_client(&served).await);
    }
    let full = fan_out(&served).await;
    // Let the last ones' buffers fill: they are then stuck in a send, the
    // longest stuck making room (well before the 2 s bound evicts them).
    tokio::time::sleep(Duration::from_millis(300)).await;
    operator_gets_records(&served).await;
    let t = fan_out(&served).await;
    assert_eq!(full["clients"], MAX_CLIENTS, "every slot was taken: {full}");
    assert!(t["evicted"].as_u64().expect("evicted counted") >= 1, "{t}");
    drop(deaf);
}

/// A WebSocket upgrade with these extra headers: the status, and the body
/// of a refusal.
async fn upgrade_with(served: &Served, origin: Option<&str>) -> (u16, Value) {
    let mut request = served.ws_url("").into_client_request().expect("request");
    if let Some(o) = origin {
        request
            .headers_mut()
            .insert("origin", HeaderValue::from_str(o).expect("ascii"));
    }
    match tokio_tungstenite::connect_async(request).await {
        Ok((_, response)) => (response.status().as_u16(), Value::Null),
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => {
            let body = response.body().as_deref().unwrap_or_default();
            (
                response.status().as_u16(),
                serde_json::from_slice(body).unwrap_or(Value::Null),
            )
        }
        Err(e) => panic!("upgrade: {e}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_foreign_origin_is_refused_and_the_own_origin_or_none_upgrades() {
    let served = Served::start();
    let own = served.base_url();
    assert_eq!(
        upgrade_with(&served, None).await.0,
        101,
        "no Origin: not a browser"
    );
    assert_eq!(
        upgrade_with(&served, Some(&own)).await.0,
        101,
        "same origin"
    );
    for foreign in [
        "http://evil.example",
        "null",
        &format!("{own}.evil.example"),
        "http://127.0.0.1:1",
    ] {
        let (status, body) = upgrade_with(&served, Some(foreign)).await;
        assert_eq!(status, 403, "Origin {foreign}: {body}");
        assert!(body["error"].is_string(), "a JSON error body: {body}");
    }
}

/// `VmRSS` or `VmHWM` of process `pid` (bytes).
fn vm(pid: u32, key: &str) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("proc status");
    let kib: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix(key))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("{key} in /proc/{pid}/status"));
    kib * 1024
}

/// GETs `path` over HTTP/1.0 and counts the body's lines without keeping it.
fn download_lines(addr: &str, path: &str) -> (u16, usize) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(30)))
        .expect("timeout");
    write!(
        s,
        "GET {path} HTTP/1.0\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\n\r\n"
    )
    .expect("request");
    let mut buf = vec![0u8; 1 << 16];
    let (mut head, mut lines, mut status) = (Vec::new(), 0, None);
    loop {
        let n = s.read(&mut buf).expect("read");
        if n == 0 {
            return (status.unwrap_or(0), lines);
        }
        let mut chunk = &buf[..n];
        if status.is_none() {
            head.extend_from_slice(chunk);
            let Some(end) = head.windows(4).position(|w| w == b"\r\n\r\n") else {
                continue;
            };
            let text = String::from_utf8_lossy(&head[..end]).to_string();
            status = text.split_whitespace().nth(1).and_then(|c| c.parse().ok());
            let body_start = end + 4 - (head.len() - n);
            chunk = &chunk[body_start..];
        }
        lines += chunk.iter().filter(|&&b| b == b'\n').count();
    }
}

/// Long enough that its CSV (~395 B a row, 500 rows a simulated second:
/// 158 MB) held whole, as the server once did, is well over the bound.
const LONG_RUN_S: f64 = 800.0;
const RSS_BOUND: u64 = 64 * 1024 * 1024;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_long_runs_csv_download_does_not_grow_the_servers_memory() {
    let served = Served::start();
    let pid = served.child.id();
    let (status, body) = served
        .api(
            "POST",
            "/api/experiments",
            Some(json!({"runs": [{"scenario": "translate", "duration_s": LONG_RUN_S}]})),
        )
        .await;
    assert_eq!(status, 202, "{body}");
    let id = body["id"].as_str().expect("id").to_owned();
    let start = Instant::now();
    loop {
        let (_, report) = served
            .api("GET", &format!("/api/experiments/{id}"), None)
            .await;
        if report["status"] == "done" {
            break;
        }
        assert_eq!(report["status"], "running", "{report}");
        assert!(start.elapsed() < Duration::from_secs(60), "run never done");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Peak RSS from here on: VmHWM reset (where the kernel allows), and
    // VmRSS sampled every 2 ms besides.
    let hwm_reset = std::fs::write(format!("/proc/{pid}/clear_refs"), "5").is_ok();
    let before = vm(pid, "VmRSS:");
    let sampling = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let sampler = std::thread::Builder::new()
        .name("e2e-rss-sampler".into())
        .spawn({
            let sampling = sampling.clone();
            move || {
                let mut peak = 0;
                while sampling.load(std::sync::atomic::Ordering::Relaxed) {
                    peak = peak.max(vm(pid, "VmRSS:"));
                    std::thread::sleep(Duration::from_millis(2));
                }
                peak
            }
        })
        .expect("sampler thread");
    let (addr, path) = (
        served.addr.clone(),
        format!("/api/experiments/{id}/runs/0.csv"),
    );
    let (status, lines) = tokio::task::spawn_blocking(move || download_lines(&addr, &path))
        .await
        .expect("download");
    sampling.store(false, std::sync::atomic::Ordering::Relaxed);
    let mut peak = sampler.join().expect("sampler");
    if hwm_reset {
        peak = peak.max(vm(pid, "VmHWM:"));
    }
    assert_eq!(status, 200);
    let rows = (LONG_RUN_S / 0.002).round() as usize;
    assert_eq!(lines, rows + 1, "every row and the header arrived");
    let grown = peak.saturating_sub(before);
    eprintln!(
        "CSV of {rows} rows: server RSS {} MB before, peak {} MB (+{} KB)",
        before >> 20,
        peak >> 20,
        grown >> 10
    );
    assert!(
        grown < RSS_BOUND,
        "the download grew the server's RSS by {} MB (bound 64 MB)",
        grown >> 20
    );
}
