//! `tandem bench udp`: round-trip time to the (stand-in) Go1 and the
//! send-time jitter of HighCmd at the control rate.

use std::net::SocketAddr;
use std::time::Duration;

use crate::bench::udp::{Quantiles, UdpBenchConfig, run as run_udp};
use anyhow::Context;
use clap::Args;

/// `tandem bench udp`.
#[derive(Debug, Args)]
pub struct UdpArgs {
    /// How long to run, s.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Send rate, Hz.
    #[arg(long, default_value_t = 500.0)]
    pub rate_hz: f64,
    /// A running robot or `tandem fake-go1`; default: an in-process stand-in on loopback.
    #[arg(long, value_name = "ADDR")]
    pub robot: Option<SocketAddr>,
    /// SCHED_FIFO priority of the sending thread (as the control loop's;
    /// 0: normal scheduling).
    #[arg(long, default_value_t = 80)]
    pub realtime_priority: u8,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs the UDP bench and prints its report.
///
/// # Errors
/// Bad arguments or a socket error.
pub fn run(args: &UdpArgs) -> anyhow::Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 3600.0) {
        anyhow::bail!("--seconds must be finite, > 0 and ≤ 3600");
    }
    if !(args.rate_hz.is_finite() && (1.0..=10_000.0).contains(&args.rate_hz)) {
        anyhow::bail!("--rate-hz must be finite and within 1 … 10000 Hz");
    }
    let report = run_udp(&UdpBenchConfig {
        duration: Duration::from_secs_f64(args.seconds),
        rate_hz: args.rate_hz,
        robot_addr: args.robot,
        realtime_priority: args.realtime_priority,
        ..UdpBenchConfig::default()
    })
    .context("UDP bench")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let row = |name: &str, q: &Quantiles| {
        println!(
            "{name:<28} {:>8.1} {:>8.1} {:>8.1} {:>9.1}   ({} samples)",
            q.p50_us, q.p99_us, q.p999_us, q.max_us, q.count
        );
    };
    println!(
        "{} periods at {} Hz, {} missed, {} replies lost; SCHED_FIFO {}",
        report.periods,
        report.rate_hz,
        report.missed_periods,
        report.replies_lost,
        report
            .realtime
            .fifo_priority
            .map_or_else(|| "off".to_owned(), |p| p.to_string())
    );
    if let Some(w) = &report.realtime.warning {
        println!("({w})");
    }
    println!(
        "{:<28} {:>8} {:>8} {:>8} {:>9}",
        "µs", "p50", "p99", "p99.9", "max"
    );
    row("UDP round trip", &report.round_trip);
    row("HighCmd send lateness", &report.send_lateness);
    row("HighCmd interval jitter", &report.send_interval_jitter);
    Ok(())
}
