//! `tandem bench flood`: how fast the REST e-stop answers with the server
//! flooded. It floods a server — the real one
//! in-process (sim backend, loopback), or a running one given by address
//! and token — with idle TCP connections, WebSocket telemetry clients
//! that never read and, optionally, slow clients trickling a request head;
//! then times `POST /api/control/estop`, each on a fresh connection, and
//! reads the server's connection counters from `GET /api/state`.
//! Repeated e-stops need no reset: one while already estopped answers 200.
//! Every count and wait is bounded, so it ends by itself.

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use serde::Serialize;
use tokio::sync::watch;

use super::flood_clients::{exchange, open_idle, open_websockets, run_slow, timed_estop};
use tandem_server::{Server, ServerConfig, ServerError, http, random_token};

/// Where the flood goes.
#[derive(Debug, Clone)]
pub enum FloodTarget {
    /// The real server, started in this process on a loopback port.
    InProcess(Box<ServerConfig>),
    /// A running server (it will be e-stopped).
    Remote {
        /// Its address.
        addr: SocketAddr,
        /// Its API token.
        token: String,
    },
}

/// What to run.
#[derive(Debug, Clone)]
pub struct FloodConfig {
    /// Idle TCP connections (never send a byte).
    pub idle: usize,
    /// WebSocket telemetry clients that never read.
    pub websockets: usize,
    /// Slow clients (one byte of a head every 100 ms).
    pub slow: usize,
    /// Timed e-stops.
    pub tries: usize,
    /// Pause between e-stops.
    pub pause: Duration,
    /// The server.
    pub target: FloodTarget,
}

/// The most of each kind of client, and of tries.
pub const MAX_CLIENTS: usize = 100_000;
/// The most e-stop tries.
pub const MAX_TRIES: usize = 10_000;
/// The e-stops stop after this long whatever `tries` says.
pub const MAX_TRYING: Duration = Duration::from_secs(120);

/// Asked for and opened.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Opened {
    /// Asked for.
    pub asked: usize,
    /// Connected (for WebSockets: upgraded).
    pub open: usize,
}

/// E-stop answer times (ms, connect to last byte, failures included).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct AnswerMs {
    /// Fastest.
    pub min: f64,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Slowest.
    pub max: f64,
}

impl AnswerMs {
    /// Nearest-rank quantiles of `seconds`.
    #[must_use]
    pub fn of(seconds: &[f64]) -> Self {
        let mut ms: Vec<f64> = seconds.iter().map(|s| s * 1e3).collect();
        ms.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let rank = ((p * ms.len() as f64).ceil() as usize).clamp(1, ms.len().max(1));
            ms.get(rank - 1).copied().unwrap_or(0.0)
        };
        Self {
            min: ms.first().copied().unwrap_or(0.0),
            p50: q(0.50),
            p99: q(0.99),
            max: ms.last().copied().unwrap_or(0.0),
        }
    }
}

/// The figures.
#[derive(Debug, Clone, Serialize)]
pub struct FloodReport {
    /// `in-process` or the address.
    pub target: String,
    /// Idle connections.
    pub idle: Opened,
    /// Non-reading WebSocket clients.
    pub websockets: Opened,
    /// Slow clients.
    pub slow: usize,
    /// Slow clients' reconnects.
    pub slow_reconnects: u64,
    /// E-stops sent.
    pub tries: usize,
    /// E-stops answered 200.
    pub answered: usize,
    /// Answer times.
    pub estop_ms: AnswerMs,
    /// `GET /api/state`'s `connections` afterwards (if it answered).
    pub connections: Option<serde_json::Value>,
    /// `GET /api/state`'s `telemetry` afterwards (if it answered).
    pub telemetry: Option<serde_json::Value>,
}

/// Runs the flood and the timed e-stops.
///
/// # Errors
/// Counts out of bounds, or the in-process server could not start.
pub async fn bench_flood(config: &FloodConfig) -> Result<FloodReport, ServerError> {
    let too_many = |what: &'static str| ServerError::Io {
        context: what,
        source: std::io::Error::other("out of bounds"),
    };
    if [config.idle, config.websockets, config.slow]
        .iter()
        .any(|&n| n > MAX_CLIENTS)
    {
        return Err(too_many("client counts must be ≤ 100000"));
    }
    if !(1..=MAX_TRIES).contains(&config.tries) {
        return Err(too_many("tries must be within 1..=10000"));
    }
    // The clients need descriptors too.
    let _ = http::raise_descriptor_limit();
    let (addr, token, server) = match &config.target {
        FloodTarget::Remote { addr, token } => (*addr, token.clone(), None),
        FloodTarget::InProcess(server_config) => {
            let token = random_token()?;
            let server = Server::start(server_config, token.clone())?;
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
                .await
                .map_err(ServerError::io("binding the bench listener"))?;
            let addr = listener
                .local_addr()
                .map_err(ServerError::io("reading the bench address"))?;
            let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
            let serving = tokio::spawn(server.serve(listener, async {
                let _ = stopped.await;
            }));
            (addr, token, Some((stop, serving)))
        }
    };
    let websockets = open_websockets(addr, &token, config.websockets).await;
    let idle = open_idle(addr, config.idle).await;
    let (stop_slow, slow_stopped) = watch::channel(false);
    let slow = tokio::spawn(run_slow(addr, config.slow, slow_stopped));
    // Let the slow clients get going and the server settle.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (tries, pause) = (config.tries, config.pause);
    let timing_token = token.clone();
    let (seconds, answered, state) = tokio::task::spawn_blocking(move || {
        let start = Instant::now();
        let mut seconds = Vec::with_capacity(tries);
        let mut answered = 0;
        while seconds.len() < tries && start.elapsed() < MAX_TRYING {
            let (ok, s) = timed_estop(addr, &timing_token);
            answered += usize::from(ok);
            seconds.push(s);
            std::thread::sleep(pause);
        }
        let state = exchange(addr, "GET", "/api/state", &timing_token)
            .filter(|(status, _)| *status == 200)
            .and_then(|(_, body)| serde_json::from_slice::<serde_json::Value>(&body).ok());
        (seconds, answered, state)
    })
    .await
    .map_err(|e| ServerError::Io {
        context: "joining the e-stop timer",
        source: std::io::Error::other(e.to_string()),
    })?;
    let _ = stop_slow.send(true);
    let slow_reconnects = tokio::time::timeout(Duration::from_secs(5), slow)
        .await
        .ok()
        .and_then(Result::ok)
        .unwrap_or(0);
    let report = FloodReport {
        target: server
            .as_ref()
            .map_or_else(|| addr.to_string(), |_| "in-process".to_owned()),
        idle: Opened {
            asked: config.idle,
            open: idle.len(),
        },
        websockets: Opened {
            asked: config.websockets,
            open: websockets.len(),
        },
        slow: config.slow,
        slow_reconnects,
        tries: seconds.len(),
        answered,
        estop_ms: AnswerMs::of(&seconds),
        connections: state.as_ref().and_then(|s| s.get("connections").cloned()),
        telemetry: state.as_ref().and_then(|s| s.get("telemetry").cloned()),
    };
    drop(idle);
    drop(websockets);
    if let Some((stop, serving)) = server {
        let _ = stop.send(());
        let _ = tokio::time::timeout(Duration::from_secs(10), serving).await;
    }
    Ok(report)
}

/// The report as text.
#[must_use]
pub fn format_report(r: &FloodReport) -> String {
    let mut s = format!(
        "flood of {}: {} idle connections ({} open), {} WebSocket clients never reading ({} open), {} slow clients ({} reconnects)\n",
        r.target,
        r.idle.asked,
        r.idle.open,
        r.websockets.asked,
        r.websockets.open,
        r.slow,
        r.slow_reconnects,
    );
    let e = &r.estop_ms;
    s += &format!(
        "e-stop, fresh connection each: {} of {} answered 200; ms min / p50 / p99 / max: {:.2} / {:.2} / {:.2} / {:.2}\n",
        r.answered, r.tries, e.min, e.p50, e.p99, e.max
    );
    if let Some(c) = &r.connections {
        s += &format!("server connections: {c}\n");
    }
    if let Some(t) = &r.telemetry {
        s += &format!("server telemetry: {t}\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_quantiles() {
        let s: Vec<f64> = (1..=100).map(|i| f64::from(i) * 1e-3).collect();
        let q = AnswerMs::of(&s);
        assert!((q.min - 1.0).abs() < 1e-9);
        assert!((q.p50 - 50.0).abs() < 1e-9);
        assert!((q.p99 - 99.0).abs() < 1e-9);
        assert!((q.max - 100.0).abs() < 1e-9);
        let one = AnswerMs::of(&[0.002]);
        assert!((one.p99 - 2.0).abs() < 1e-9);
        assert!((AnswerMs::of(&[]).max).abs() < 1e-9);
    }
}
