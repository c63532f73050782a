//! `tandem bench flood [--idle 2000] [--websockets 256] [--slow 0]
//! [--tries 200] [--target ADDR --token T] [--config tandem.toml] [--json]`:
//! the REST e-stop's answer time with the server flooded by idle, slow and
//! non-reading WebSocket clients. Without `--target` it floods
//! the real server started in-process on a loopback port.

use std::net::SocketAddr;
use std::time::Duration;

use crate::bench::flood::{
    FloodConfig, FloodTarget, MAX_CLIENTS, MAX_TRIES, bench_flood, format_report,
};
use anyhow::Context;
use clap::Args;

use super::serve::{ServeArgs, init_logging, resolve, runtime};

/// `tandem bench flood`.
#[derive(Debug, Args)]
pub struct FloodArgs {
    /// Idle TCP connections (connect, never send).
    #[arg(long, default_value_t = 2000)]
    pub idle: usize,
    /// WebSocket telemetry clients (with the token) that never read.
    #[arg(long, default_value_t = 256)]
    pub websockets: usize,
    /// Slow clients sending a request head one byte every 100 ms.
    #[arg(long, default_value_t = 0)]
    pub slow: usize,
    /// Timed e-stops, each on a fresh connection.
    #[arg(long, default_value_t = 200)]
    pub tries: usize,
    /// Pause between e-stops (ms).
    #[arg(long, default_value_t = 10)]
    pub pause_ms: u64,
    /// A running server to flood instead (it is e-stopped); needs --token.
    #[arg(long, value_name = "ADDR", requires = "token")]
    pub target: Option<SocketAddr>,
    /// The target's API token.
    #[arg(long, value_name = "T")]
    pub token: Option<String>,
    /// Configuration of the in-process server (as for `tandem serve`).
    #[arg(long, value_name = "tandem.toml", conflicts_with = "target")]
    pub config: Option<std::path::PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the flood and prints the figures on stdout.
///
/// # Errors
/// Out-of-bounds counts, an invalid configuration, or a server that
/// cannot start.
pub fn run(a: &FloodArgs) -> anyhow::Result<()> {
    for (flag, n) in [
        ("--idle", a.idle),
        ("--websockets", a.websockets),
        ("--slow", a.slow),
    ] {
        anyhow::ensure!(n <= MAX_CLIENTS, "{flag} must be ≤ {MAX_CLIENTS}");
    }
    anyhow::ensure!(
        (1..=MAX_TRIES).contains(&a.tries),
        "--tries must be within 1..={MAX_TRIES}"
    );
    anyhow::ensure!(a.pause_ms <= 10_000, "--pause-ms must be ≤ 10000");
    if a.target.is_none() {
        init_logging();
    }
    let target = match (a.target, &a.token) {
        (Some(addr), Some(token)) => FloodTarget::Remote {
            addr,
            token: token.clone(),
        },
        _ => FloodTarget::InProcess(Box::new(resolve(&ServeArgs {
            config: a.config.clone(),
            ..ServeArgs::default()
        })?)),
    };
    let fanout_priority = match &target {
        FloodTarget::InProcess(c) => c.telemetry.fanout_priority,
        FloodTarget::Remote { .. } => 0,
    };
    let config = FloodConfig {
        idle: a.idle,
        websockets: a.websockets,
        slow: a.slow,
        tries: a.tries,
        pause: Duration::from_millis(a.pause_ms),
        target,
    };
    let report = runtime(fanout_priority)?
        .block_on(bench_flood(&config))
        .context("flood bench")?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", format_report(&report));
    }
    Ok(())
}
