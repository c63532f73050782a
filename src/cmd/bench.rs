//! `tandem bench loop --seconds S --clients N[,M…]`: the control loop's
//! lateness and overruns and the tick-to-client latency, per client count;
//! `tandem bench udp`, `tandem bench dds`, `tandem bench flood` and `tandem bench estop` in
//! their own files. The dashboard's benches (`bench ui`, `bench drive`) are
//! `tandem-dev`'s (dev/), a developer tool outside this binary.

use crate::bench::control_loop::{BenchConfig, bench_loop, format_table};
use clap::{Args, Subcommand};

use super::serve::{ServeArgs, init_logging, resolve, runtime};

/// `tandem bench …`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    what: BenchCommand,
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// The control loop with WebSocket clients.
    Loop(LoopArgs),
    /// Go1 link: UDP round trip and HighCmd send-time jitter.
    Udp(super::bench_udp::UdpArgs),
    /// State → command latency: the Go2's DDS link beside the Go1's UDP.
    Dds(super::bench_dds::DdsArgs),
    /// The REST e-stop's answer time under a flood of connections.
    Flood(super::bench_flood::FloodArgs),
    /// The e-stop's round trip, idle and under streaming load.
    Estop(super::bench_estop::EstopBenchArgs),
}

#[derive(Debug, Args)]
struct LoopArgs {
    /// Seconds per phase.
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Client counts, one phase each.
    #[arg(long, value_delimiter = ',', default_value = "0,50")]
    clients: Vec<usize>,
    /// Foxglove clients in every phase, each subscribed to every channel
    /// (serves the Foxglove port on a free loopback port).
    #[arg(long, default_value_t = 0)]
    foxglove_clients: usize,
    /// Server configuration (as for `tandem serve`).
    #[arg(long, value_name = "tandem.toml")]
    config: Option<std::path::PathBuf>,
    /// Override `telemetry.flush_ms`.
    #[arg(long)]
    flush_ms: Option<u64>,
    /// Override `telemetry.fanout_priority`.
    #[arg(long)]
    fanout_priority: Option<u8>,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs the bench and prints the figures on stdout.
///
/// # Errors
/// Invalid arguments or configuration, or a server that cannot start.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    let a = match &args.what {
        BenchCommand::Loop(a) => a,
        BenchCommand::Udp(u) => return super::bench_udp::run(u),
        BenchCommand::Dds(d) => return super::bench_dds::run(d),
        BenchCommand::Flood(f) => return super::bench_flood::run(f),
        BenchCommand::Estop(e) => return super::bench_estop::run(e),
    };
    if !(a.seconds.is_finite() && a.seconds > 0.0) {
        anyhow::bail!("--seconds must be finite and > 0");
    }
    init_logging();
    let mut server = resolve(&ServeArgs {
        config: a.config.clone(),
        ..ServeArgs::default()
    })?;
    if let Some(ms) = a.flush_ms {
        anyhow::ensure!((1..=20).contains(&ms), "--flush-ms must be within 1..=20");
        server.telemetry.flush_ns = ms * 1_000_000;
    }
    if let Some(p) = a.fanout_priority {
        anyhow::ensure!(
            p < server.control.realtime_priority || p == 0,
            "--fanout-priority must be below control.realtime_priority"
        );
        server.telemetry.fanout_priority = p;
    }
    let fanout_priority = server.telemetry.fanout_priority;
    let config = BenchConfig {
        seconds: a.seconds,
        clients: a.clients.clone(),
        foxglove_clients: a.foxglove_clients,
        server,
    };
    let reports = runtime(fanout_priority)?.block_on(bench_loop(&config))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        print!("{}", format_table(&reports));
    }
    Ok(())
}
