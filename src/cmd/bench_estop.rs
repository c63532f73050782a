//! `tandem bench estop [--readers 200] [--foxglove 50] [--drive-hz 50]
//! [--count-only] [--tries 100] [--pause-ms 20] [--bin PATH] [--json]`: the e-stop's
//! round trip through REST and through Foxglove, idle and then under
//! streaming load, in one run against a `tandem serve` child process.
//! See `bench::estop_load`.

use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::Args;

use crate::bench::estop_load::{Load, MAX_DRIVE_HZ, MAX_LOAD_CLIENTS, bench_estop, format_report};

/// `tandem bench estop`.
#[derive(Debug, Args)]
pub struct EstopBenchArgs {
    /// Telemetry readers at the full rate, each reading every message.
    #[arg(long, default_value_t = 200)]
    pub readers: usize,
    /// Foxglove clients, each subscribed to every channel.
    #[arg(long, default_value_t = 50)]
    pub foxglove: usize,
    /// A manual driver sending this many targets a second (0: none).
    #[arg(long, default_value_t = 50)]
    pub drive_hz: u32,
    /// Readers only count bytes instead of parsing every message as the
    /// dashboard does: they take every message the server can send.
    #[arg(long)]
    pub count_only: bool,
    /// Timed e-stops per phase (each through REST, then Foxglove).
    #[arg(long, default_value_t = 100)]
    pub tries: usize,
    /// Pause between tries (ms).
    #[arg(long, default_value_t = 20)]
    pub pause_ms: u64,
    /// The `tandem` binary that serves; default: this one.
    #[arg(long, value_name = "PATH")]
    pub bin: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs the bench and prints the figures on stdout.
///
/// # Errors
/// Out-of-bounds arguments, or a server that does not start.
pub fn run(a: &EstopBenchArgs) -> anyhow::Result<()> {
    for (flag, n) in [("--readers", a.readers), ("--foxglove", a.foxglove)] {
        anyhow::ensure!(n <= MAX_LOAD_CLIENTS, "{flag} must be ≤ {MAX_LOAD_CLIENTS}");
    }
    anyhow::ensure!(
        a.drive_hz <= MAX_DRIVE_HZ,
        "--drive-hz must be ≤ {MAX_DRIVE_HZ}"
    );
    anyhow::ensure!(
        (1..=10_000).contains(&a.tries),
        "--tries must be within 1..=10000"
    );
    anyhow::ensure!(a.pause_ms <= 10_000, "--pause-ms must be ≤ 10000");
    let bin = match &a.bin {
        Some(b) => b.clone(),
        None => std::env::current_exe().context("this binary's path")?,
    };
    let scratch = std::env::temp_dir().join(format!("tandem-bench-estop-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).context("a scratch folder")?;
    let _ = tandem_server::http::raise_descriptor_limit();
    let reports = bench_estop(
        &bin,
        &scratch,
        Load {
            readers: a.readers,
            foxglove: a.foxglove,
            drive_hz: a.drive_hz,
            parse: !a.count_only,
        },
        a.tries,
        Duration::from_millis(a.pause_ms),
    );
    let _ = std::fs::remove_dir_all(&scratch);
    let reports = reports?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        print!("{}", format_report(&reports));
    }
    Ok(())
}
