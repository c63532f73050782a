//! `tandem bench loop`: runs the real server (sim backend) in-process for
//! a while per client count, with that many WebSocket clients reading
//! full-rate telemetry, and reports the loop's lateness and overruns and
//! the tick-to-client latency (receive time minus the tick's scheduled
//! time on the grid, for every record and for the newest of each message).
//! `tandem bench flood` (the e-stop under a flood of connections) is in
//! [`super::flood`].

use std::time::Duration;

use futures_util::StreamExt;
use serde::{Deserialize, Serialize};
use tandem_core::loop_stats::{DurationHistogram, DurationSummary, LoopStatsSnapshot};
use tokio::sync::watch;
use tokio_tungstenite::tungstenite::Message;

use tandem_server::realtime::RealtimeReport;
use tandem_server::{Server, ServerConfig, ServerError, clock, random_token};

/// What to run.
#[derive(Debug, Clone)]
pub struct BenchConfig {
    /// Seconds per phase.
    pub seconds: f64,
    /// One phase per client count.
    pub clients: Vec<usize>,
    /// Foxglove clients in every phase (the Foxglove port is served when
    /// there are any).
    pub foxglove_clients: usize,
    /// Server settings (listen address and backend are overridden).
    pub server: ServerConfig,
}

/// Tick-to-client latency of one phase (all clients together).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LatencyReport {
    /// Every record: receive time − its tick's grid time.
    pub every_record: DurationSummary,
    /// The newest record of each message.
    pub newest_record: DurationSummary,
    /// Records received, all clients.
    pub records: u64,
    /// Messages lost by lagging clients.
    pub lost_messages: u64,
}

/// One phase's figures.
#[derive(Debug, Clone, Serialize)]
pub struct PhaseReport {
    /// WebSocket clients.
    pub clients: usize,
    /// Seconds run.
    pub seconds: f64,
    /// What real-time support the loop got.
    pub realtime: RealtimeReport,
    /// SCHED_FIFO priority asked for the pump and async workers (0: none).
    pub fanout_priority: u8,
    /// Telemetry flush period (ms).
    pub flush_ms: f64,
    /// The loop's statistics over the phase.
    #[serde(rename = "loop")]
    pub loop_stats: LoopStatsSnapshot,
    /// Latency, if there were clients.
    pub latency: Option<LatencyReport>,
    /// Foxglove clients.
    pub foxglove_clients: usize,
    /// Tick-to-Foxglove-client latency of `/control/command`, if there
    /// were Foxglove clients.
    pub foxglove_latency: Option<DurationSummary>,
    /// Batches the Foxglove clients lost.
    pub foxglove_lost: u64,
}

#[derive(Deserialize)]
struct Lag {
    lost_messages: u64,
}

/// The `seq` of every record in a telemetry message, by a plain scan: the
/// bench's clients share the server's two cores, so they stay cheap (a
/// full JSON parse of every message would measure the clients).
fn seqs(text: &str) -> impl Iterator<Item = u64> + '_ {
    text.split("\"seq\":").skip(1).filter_map(|rest| {
        let end = rest
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(rest.len());
        rest[..end].parse().ok()
    })
}

struct ClientResult {
    every: Box<DurationHistogram>,
    newest: Box<DurationHistogram>,
    lost: u64,
}

async fn client(
    url: String,
    epoch_ns: u64,
    period_ns: u64,
    mut stop: watch::Receiver<bool>,
) -> Option<ClientResult> {
    let (mut ws, _) = tokio_tungstenite::connect_async(url.as_str()).await.ok()?;
    let mut result = ClientResult {
        every: Box::default(),
        newest: Box::default(),
        lost: 0,
    };
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            msg = ws.next() => {
                let Some(Ok(Message::Text(text))) = msg else { break };
                let now = clock::now_ns();
                let text = text.as_str();
                if text.starts_with("{\"type\":\"telemetry\"") {
                    let mut newest = None;
                    for seq in seqs(text) {
                        result.every.record(now.saturating_sub(epoch_ns + seq * period_ns));
                        newest = Some(seq);
                    }
                    if let Some(seq) = newest {
                        result.newest.record(now.saturating_sub(epoch_ns + seq * period_ns));
                    }
                } else if let Ok(lag) = serde_json::from_str::<Lag>(text) {
                    result.lost += lag.lost_messages;
                }
            }
        }
    }
    let _ = ws.close(None).await;
    Some(result)
}

async fn phase(config: &BenchConfig, clients: usize) -> Result<PhaseReport, ServerError> {
    let token = random_token()?;
    let server = Server::start(&config.server, token.clone())?;
    let epoch_ns = server.epoch_ns();
    let state = server.state();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .map_err(ServerError::io("binding the bench listener"))?;
    let addr = listener
        .local_addr()
        .map_err(ServerError::io("reading the bench address"))?;
    let foxglove_url = if config.foxglove_clients > 0 {
        let fox = tokio::net::TcpListener::bind("127.0.0.1:0")
            .await
            .map_err(ServerError::io("binding the bench's Foxglove listener"))?;
        Some(format!("ws://{}", server.serve_foxglove(fox)?))
    } else {
        None
    };
    // `[ros2] enabled` in the bench's --config: the loop measured with
    // the ROS 2 participant publishing beside it.
    if config.server.ros2.enabled {
        let _ = server.serve_ros2(&config.server.ros2)?;
    }
    let (stop_server, server_stopped) = tokio::sync::oneshot::channel::<()>();
    let serving = tokio::spawn(server.serve(listener, async {
        let _ = server_stopped.await;
    }));
    let (stop_tx, stop_rx) = watch::channel(false);
    let url = format!("ws://{addr}/ws/telemetry?token={token}");
    let period_ns = config.server.control.period_ns;
    let tasks: Vec<_> = (0..clients)
        .map(|_| tokio::spawn(client(url.clone(), epoch_ns, period_ns, stop_rx.clone())))
        .collect();
    let foxes: Vec<_> = foxglove_url
        .iter()
        .flat_map(|u| std::iter::repeat_n(u.clone(), config.foxglove_clients))
        .map(|u| {
            tokio::spawn(super::foxglove_clients::client(
                u,
                epoch_ns,
                period_ns,
                stop_rx.clone(),
            ))
        })
        .collect();
    tokio::time::sleep(Duration::from_secs_f64(config.seconds)).await;
    let foxglove_lost = state
        .books
        .foxglove
        .lost_messages
        .load(std::sync::atomic::Ordering::Relaxed);
    let _ = stop_tx.send(true);
    let mut fox_latency = Box::<DurationHistogram>::default();
    for f in foxes {
        if let Ok(Some(r)) = f.await {
            fox_latency.merge(&r.latency);
        }
    }
    let mut every = Box::<DurationHistogram>::default();
    let mut newest = Box::<DurationHistogram>::default();
    let mut lost = 0;
    for t in tasks {
        if let Ok(Some(r)) = t.await {
            every.merge(&r.every);
            newest.merge(&r.newest);
            lost += r.lost;
        }
    }
    let _ = stop_server.send(());
    let report = serving.await.map_err(|e| ServerError::Io {
        context: "joining the bench server",
        source: std::io::Error::other(e.to_string()),
    })??;
    Ok(PhaseReport {
        clients,
        seconds: config.seconds,
        realtime: state.books.realtime.clone(),
        fanout_priority: config.server.telemetry.fanout_priority,
        flush_ms: config.server.telemetry.flush_ns as f64 / 1e6,
        loop_stats: report.stats,
        latency: (clients > 0).then(|| LatencyReport {
            every_record: every.summary(),
            newest_record: newest.summary(),
            records: every.count(),
            lost_messages: lost,
        }),
        foxglove_clients: config.foxglove_clients,
        foxglove_latency: (config.foxglove_clients > 0).then(|| fox_latency.summary()),
        foxglove_lost,
    })
}

/// Runs every phase in turn.
///
/// # Errors
/// The server could not start.
pub async fn bench_loop(config: &BenchConfig) -> Result<Vec<PhaseReport>, ServerError> {
    let mut out = Vec::with_capacity(config.clients.len());
    for &n in &config.clients {
        out.push(phase(config, n).await?);
    }
    Ok(out)
}

/// The phases as a text table.
#[must_use]
pub fn format_table(reports: &[PhaseReport]) -> String {
    let mut s = String::new();
    if let Some(first) = reports.first() {
        let rt = &first.realtime;
        let fifo = rt
            .fifo_priority
            .map_or_else(|| "not granted".to_owned(), |p| format!("{p} granted"));
        let memory = if rt.memory_locked {
            "locked"
        } else {
            "not locked"
        };
        let fanout = if first.fanout_priority > 0 {
            format!("SCHED_FIFO {}", first.fanout_priority)
        } else {
            "normal scheduling".to_owned()
        };
        s += &format!(
            "control thread SCHED_FIFO {fifo}, memory {memory}; telemetry flush {} ms, fan-out {fanout}\n",
            first.flush_ms
        );
    }
    s += "clients  seconds  ticks    overruns  lateness µs p50 / p99 / p99.9 / max   period µs min / max   tick→client ms, every record p50 / p99 / max; newest p50 / p99; lost msgs   foxglove clients: tick→client ms p50 / p99 / max; lost batches\n";
    for r in reports {
        let l = &r.loop_stats.lateness;
        let lat = r.latency.map_or_else(
            || "-".to_owned(),
            |x| {
                format!(
                    "{:.2} / {:.2} / {:.2}   {:.2} / {:.2}   {}",
                    x.every_record.p50_us / 1e3,
                    x.every_record.p99_us / 1e3,
                    x.every_record.max_us / 1e3,
                    x.newest_record.p50_us / 1e3,
                    x.newest_record.p99_us / 1e3,
                    x.lost_messages
                )
            },
        );
        let fox = r.foxglove_latency.map_or_else(
            || "-".to_owned(),
            |x| {
                format!(
                    "{}: {:.2} / {:.2} / {:.2}; {}",
                    r.foxglove_clients,
                    x.p50_us / 1e3,
                    x.p99_us / 1e3,
                    x.max_us / 1e3,
                    r.foxglove_lost
                )
            },
        );
        s += &format!(
            "{:<8} {:<8.0} {:<8} {:<9} {:.1} / {:.1} / {:.1} / {:.1}    {:.1} / {:.1}    {lat}   {fox}\n",
            r.clients,
            r.seconds,
            r.loop_stats.ticks,
            r.loop_stats.overruns,
            l.p50_us,
            l.p99_us,
            l.p999_us,
            l.max_us,
            r.loop_stats.period_min_us,
            r.loop_stats.period_max_us,
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seq_scan_matches_the_wire() {
        let recs: Vec<_> = [7u64, 8, 9]
            .iter()
            .map(|&seq| tandem_core::telemetry::TelemetryRecord {
                seq,
                ..Default::default()
            })
            .collect();
        let text = tandem_server::telemetry::TelemetryBatch::encode(&recs);
        assert!(text.as_str().starts_with("{\"type\":\"telemetry\""));
        assert_eq!(seqs(text.as_str()).collect::<Vec<_>>(), vec![7, 8, 9]);
    }
}
