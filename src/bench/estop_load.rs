//! `tandem bench estop`: the e-stop's round trip while the server streams
//! to many readers. It starts `tandem serve` as a child process (sim
//! backend, the Foxglove port with control), and in one run times the
//! e-stop twice: idle, then under the streaming load a lab's worst day
//! brings — full-rate telemetry readers that read everything, Foxglove
//! clients subscribed to every channel, and a manual driver sending its
//! deadman at a fixed rate — all on the same cores as the server.
//!
//! Each try presses the e-stop two ways, one after the other:
//! - REST: `POST /api/control/estop` on a fresh connection (connect to last
//!   byte), as the dashboard's button does when its pooled connection
//!   was closed; the answer comes once the loop has applied the press;
//! - Foxglove: the `/tandem/estop` service call on an open session (send to
//!   response), as Foxglove's panel does.
//!
//! Repeated e-stops need no reset: one while already e-stopped is a new
//! press that the loop applies and the answer confirms. The load clients
//! run on this process's own async workers; the two timers each on a
//! thread of their own, so the load cannot delay the clock that judges it.

use std::net::SocketAddr;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use futures_util::{SinkExt, StreamExt};
use serde::Serialize;
use tandem_core::protocol::ws::ServerMessage;
use tokio::sync::watch;
use tokio_tungstenite::tungstenite::Message;

use super::flood::AnswerMs;
use super::flood_clients::{exchange, timed_estop};
use super::foxglove_clients::{self, Ws};
use super::serve_child::ServeChild;

/// The load of one phase.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Load {
    /// Full-rate telemetry readers.
    pub readers: usize,
    /// Foxglove clients subscribed to every channel.
    pub foxglove: usize,
    /// Manual drive messages per second (0: no driver).
    pub drive_hz: u32,
    /// Readers parse every message as the dashboard does (false: they only
    /// count bytes, so they take every message the server can send).
    pub parse: bool,
}

impl Load {
    /// No load at all.
    pub const IDLE: Self = Self {
        readers: 0,
        foxglove: 0,
        drive_hz: 0,
        parse: true,
    };
}

/// The most of each kind of load client.
pub const MAX_LOAD_CLIENTS: usize = 2000;
/// The most drive messages per second.
pub const MAX_DRIVE_HZ: u32 = 1000;

/// What one phase measured.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseReport {
    /// `idle` or `loaded`.
    pub phase: &'static str,
    /// The load asked for.
    pub load: Load,
    /// Readers that upgraded.
    pub readers_open: usize,
    /// Foxglove clients that subscribed.
    pub foxglove_open: usize,
    /// Telemetry bytes the readers received during the tries, per second.
    pub reader_mb_per_s: f64,
    /// Drive messages sent during the tries.
    pub drive_sent: u64,
    /// E-stops pressed through REST and answered 200.
    pub rest_answered: usize,
    /// REST round trips (ms).
    pub rest_ms: AnswerMs,
    /// E-stops pressed through Foxglove and answered.
    pub foxglove_answered: usize,
    /// Foxglove round trips (ms).
    pub foxglove_ms: AnswerMs,
    /// Tries made.
    pub tries: usize,
    /// `GET /api/state`'s `loop` afterwards: whether the loop kept time.
    pub server_loop: Option<serde_json::Value>,
}

/// Runs both phases against a server `bin serve` starts.
///
/// # Errors
/// The server did not start, or a timer could not connect.
pub fn bench_estop(
    bin: &Path,
    scratch: &Path,
    load: Load,
    tries: usize,
    pause: Duration,
) -> anyhow::Result<Vec<PhaseReport>> {
    // Room on the Foxglove port for every load client and the timer.
    let config = scratch.join("tandem.toml");
    std::fs::write(
        &config,
        format!(
            "[foxglove]\nmax_clients = {}\n",
            (load.foxglove + 4).min(256)
        ),
    )?;
    let server = ServeChild::spawn_with(
        bin,
        scratch,
        &[
            "--config".to_owned(),
            config.display().to_string(),
            "--foxglove".to_owned(),
            "127.0.0.1:0".to_owned(),
            "--foxglove-control".to_owned(),
        ],
    )?;
    let foxglove: SocketAddr = server
        .state()?
        .pointer("/foxglove/listen")
        .and_then(|v| v.as_str())
        .context("the server reports no Foxglove port")?
        .parse()
        .context("the Foxglove address")?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("bench-load")
        .enable_all()
        .build()?;
    let mut reports = Vec::new();
    for (phase, load) in [("idle", Load::IDLE), ("loaded", load)] {
        let (stop, stopped) = watch::channel(false);
        let counters = Arc::new(Counters::default());
        let opened = rt.block_on(start_load(
            &server, foxglove, load, &counters, &stopped, &rt,
        ));
        // Let the clients reach full rate.
        std::thread::sleep(Duration::from_millis(if load.readers + load.foxglove > 0 {
            1500
        } else {
            200
        }));
        let bytes_before = counters.bytes.load(Ordering::Relaxed);
        let drive_before = counters.drive_sent.load(Ordering::Relaxed);
        let started = Instant::now();
        let timed = time_estops(server.addr, &server.token, foxglove, tries, pause)?;
        let seconds = started.elapsed().as_secs_f64().max(1e-3);
        let bytes = counters.bytes.load(Ordering::Relaxed) - bytes_before;
        let server_loop = server.state().ok().and_then(|s| s.get("loop").cloned());
        let _ = stop.send(true);
        rt.block_on(async { tokio::time::sleep(Duration::from_millis(300)).await });
        reports.push(PhaseReport {
            phase,
            load,
            readers_open: opened.0,
            foxglove_open: opened.1,
            reader_mb_per_s: bytes as f64 / seconds / 1e6,
            drive_sent: counters.drive_sent.load(Ordering::Relaxed) - drive_before,
            rest_answered: timed.rest_answered,
            rest_ms: AnswerMs::of(&timed.rest),
            foxglove_answered: timed.foxglove.len(),
            foxglove_ms: AnswerMs::of(&timed.foxglove),
            tries: timed.rest.len(),
            server_loop,
        });
    }
    rt.shutdown_timeout(Duration::from_secs(2));
    Ok(reports)
}

#[derive(Debug, Default)]
struct Counters {
    bytes: AtomicU64,
    drive_sent: AtomicU64,
}

/// Opens the load's clients (they run until `stopped`); how many readers
/// and Foxglove clients got in.
async fn start_load(
    server: &ServeChild,
    foxglove: SocketAddr,
    load: Load,
    counters: &Arc<Counters>,
    stopped: &watch::Receiver<bool>,
    rt: &tokio::runtime::Runtime,
) -> (usize, usize) {
    let url = format!("ws://{}/ws/telemetry?token={}", server.addr, server.token);
    // All at once, as a lab's dashboards reconnecting after a restart do.
    let connects: Vec<_> = (0..load.readers)
        .map(|_| {
            let url = url.clone();
            rt.spawn(async move { tokio_tungstenite::connect_async(url.as_str()).await })
        })
        .collect();
    let mut readers = 0;
    for connect in connects {
        if let Ok(Ok(Ok((ws, _)))) = tokio::time::timeout(CONNECT_TIMEOUT, connect).await {
            readers += 1;
            rt.spawn(read_all(ws, load.parse, counters.clone(), stopped.clone()));
        }
    }
    let fox_url = format!("ws://{foxglove}/");
    for _ in 0..load.foxglove {
        rt.spawn(foxglove_clients::client(
            fox_url.clone(),
            0,
            1,
            stopped.clone(),
        ));
    }
    if load.drive_hz > 0 {
        let (addr, token) = (server.addr, server.token.clone());
        let _ = exchange(addr, "POST", "/api/control/manual", &token);
        rt.spawn(drive(
            addr,
            token,
            load.drive_hz,
            counters.clone(),
            stopped.clone(),
        ));
    }
    // The Foxglove clients count once their sessions show on the server.
    let asked = load.foxglove;
    let deadline = tokio::time::Instant::now() + CONNECT_TIMEOUT;
    let mut foxglove_open = 0;
    loop {
        tokio::time::sleep(Duration::from_millis(100)).await;
        foxglove_open = server
            .state()
            .ok()
            .and_then(|s| {
                s.pointer("/foxglove/clients")
                    .and_then(serde_json::Value::as_u64)
            })
            .and_then(|n| usize::try_from(n).ok())
            .unwrap_or(foxglove_open);
        if foxglove_open >= asked || tokio::time::Instant::now() > deadline {
            break;
        }
    }
    (readers, foxglove_open)
}

/// How long the load's clients may take to get in.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(20);

/// A reader: every message, counted and, if `parse`, parsed.
async fn read_all(
    mut ws: Ws,
    parse: bool,
    counters: Arc<Counters>,
    mut stop: watch::Receiver<bool>,
) {
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            msg = ws.next() => match msg {
                Some(Ok(m)) => {
                    counters.bytes.fetch_add(m.len() as u64, Ordering::Relaxed);
                    // Parsed as the dashboard parses it: a reader's real cost.
                    if let (true, Message::Text(t)) = (parse, &m) {
                        let _ = serde_json::from_str::<ServerMessage>(t.as_str());
                    }
                }
                _ => break,
            },
        }
    }
    let _ = ws.close(None).await;
}

/// The manual driver: a small forward target at `hz`, replies drained.
async fn drive(
    addr: SocketAddr,
    token: String,
    hz: u32,
    counters: Arc<Counters>,
    mut stop: watch::Receiver<bool>,
) {
    let url = format!("ws://{addr}/ws/drive?token={token}");
    let Ok((mut ws, _)) = tokio_tungstenite::connect_async(url.as_str()).await else {
        return;
    };
    let mut tick = tokio::time::interval(Duration::from_secs_f64(1.0 / f64::from(hz)));
    let mut seq = 0u64;
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            _ = tick.tick() => {
                seq += 1;
                let target = format!(r#"{{"vx":0.1,"vy":0.0,"wz":0.0,"seq":{seq}}}"#);
                if ws.send(Message::Text(target.into())).await.is_err() {
                    break;
                }
                counters.drive_sent.fetch_add(1, Ordering::Relaxed);
            }
            msg = ws.next() => if !matches!(msg, Some(Ok(_))) { break },
        }
    }
    let _ = ws.close(None).await;
}

struct Timed {
    rest: Vec<f64>,
    rest_answered: usize,
    foxglove: Vec<f64>,
}

/// The timed presses, on a thread of their own (its own one-thread
/// runtime for the Foxglove session).
fn time_estops(
    addr: SocketAddr,
    token: &str,
    foxglove: SocketAddr,
    tries: usize,
    pause: Duration,
) -> anyhow::Result<Timed> {
    let token = token.to_owned();
    std::thread::Builder::new()
        .name("bench-estop-timer".into())
        .spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()?;
            rt.block_on(async move {
                let mut session = FoxgloveEstop::open(foxglove).await?;
                let mut t = Timed {
                    rest: Vec::with_capacity(tries),
                    rest_answered: 0,
                    foxglove: Vec::with_capacity(tries),
                };
                for _ in 0..tries {
                    let (ok, s) = timed_estop(addr, &token);
                    t.rest_answered += usize::from(ok);
                    t.rest.push(s);
                    if let Some(s) = session.press().await {
                        t.foxglove.push(s);
                    }
                    tokio::time::sleep(pause).await;
                }
                Ok(t)
            })
        })?
        .join()
        .map_err(|_| anyhow::anyhow!("the e-stop timer panicked"))?
}

/// A Foxglove session that only calls `/tandem/estop`.
struct FoxgloveEstop {
    ws: Ws,
    service: u32,
    call: u32,
}

/// How long one Foxglove e-stop may take before it counts as unanswered.
const FOXGLOVE_TIMEOUT: Duration = Duration::from_secs(5);

impl FoxgloveEstop {
    async fn open(addr: SocketAddr) -> anyhow::Result<Self> {
        let mut ws = foxglove_clients::connect(&format!("ws://{addr}/"))
            .await
            .context("opening the Foxglove port")?;
        let service = tokio::time::timeout(FOXGLOVE_TIMEOUT, async {
            while let Some(Ok(msg)) = ws.next().await {
                let Message::Text(t) = msg else { continue };
                let Ok(v) = serde_json::from_str::<serde_json::Value>(t.as_str()) else {
                    continue;
                };
                if v["op"] == "advertiseServices" {
                    return v["services"].as_array().and_then(|s| {
                        s.iter()
                            .find(|s| s["name"] == "/tandem/estop")
                            .and_then(|s| s["id"].as_u64())
                            .and_then(|id| u32::try_from(id).ok())
                    });
                }
            }
            None
        })
        .await
        .ok()
        .flatten()
        .context("the Foxglove port advertised no /tandem/estop")?;
        Ok(Self {
            ws,
            service,
            call: 0,
        })
    }

    /// One call: seconds from send to its response, `None` if none came.
    async fn press(&mut self) -> Option<f64> {
        self.call += 1;
        let mut frame = vec![tandem_core::foxglove::ws::opcode::SERVICE_CALL_REQUEST];
        frame.extend_from_slice(&self.service.to_le_bytes());
        frame.extend_from_slice(&self.call.to_le_bytes());
        frame.extend_from_slice(&4u32.to_le_bytes());
        frame.extend_from_slice(b"json{}");
        let t0 = Instant::now();
        self.ws.send(Message::Binary(frame.into())).await.ok()?;
        let call = self.call;
        tokio::time::timeout(FOXGLOVE_TIMEOUT, async {
            while let Some(Ok(msg)) = self.ws.next().await {
                let Message::Binary(b) = msg else { continue };
                let is_answer = b.first()
                    == Some(&tandem_core::foxglove::ws::opcode::SERVICE_CALL_RESPONSE)
                    && b.get(5..9) == Some(&call.to_le_bytes()[..]);
                if is_answer {
                    return Some(t0.elapsed().as_secs_f64());
                }
            }
            None
        })
        .await
        .ok()
        .flatten()
    }
}

/// The reports as a table.
#[must_use]
pub fn format_report(reports: &[PhaseReport]) -> String {
    let mut s = String::from(
        "phase   readers  foxglove  drive Hz  read MB/s  REST e-stop ms p50 / p99 / max (answered)   Foxglove e-stop ms p50 / p99 / max (answered)   loop lateness µs p99 / max, overruns\n",
    );
    for r in reports {
        let lat = |k: &str| {
            r.server_loop
                .as_ref()
                .and_then(|l| l.pointer(&format!("/lateness/{k}")))
                .and_then(serde_json::Value::as_f64)
                .unwrap_or(f64::NAN)
        };
        let overruns = r
            .server_loop
            .as_ref()
            .and_then(|l| l.get("overruns"))
            .and_then(serde_json::Value::as_u64)
            .unwrap_or(0);
        s += &format!(
            "{:<7} {:>7}  {:>8}  {:>8}  {:>9.1}  {:>7.1} / {:>6.1} / {:>6.1} ({}/{})   {:>13.1} / {:>6.1} / {:>6.1} ({}/{})   {:>9.0} / {:.0}, {}\n",
            r.phase,
            r.readers_open,
            r.foxglove_open,
            r.load.drive_hz,
            r.reader_mb_per_s,
            r.rest_ms.p50,
            r.rest_ms.p99,
            r.rest_ms.max,
            r.rest_answered,
            r.tries,
            r.foxglove_ms.p50,
            r.foxglove_ms.p99,
            r.foxglove_ms.max,
            r.foxglove_answered,
            r.tries,
            lat("p99_us"),
            lat("max_us"),
            overruns,
        );
    }
    s
}
