//! `tandem bench dds [--seconds S] [--domain N] [--json]`: state-to-command
//! latency through the Go2's DDS link (sample received → Move published)
//! beside the Go1's UDP link (HighState received → HighCmd sent), each
//! against its in-process stand-in, on the loop's 500 Hz grid.

use std::time::Duration;

use anyhow::Context;
use clap::Args;
use tandem_server::config::go2::MAX_DOMAIN;

use crate::bench::dds::{LinkLatency, run as run_dds};

/// `tandem bench dds`.
#[derive(Debug, Args)]
pub struct DdsArgs {
    /// How long to run each link, s.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// The DDS domain of the in-process stand-in (not the robot's 0, so a
    /// Go2 on the network never hears the bench).
    #[arg(long, default_value_t = 229, value_parser = clap::value_parser!(u16).range(0..=i64::from(MAX_DOMAIN)))]
    pub domain: u16,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs the bench and prints its report.
///
/// # Errors
/// Bad arguments, or a link that could not start.
pub fn run(args: &DdsArgs) -> anyhow::Result<()> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 3600.0) {
        anyhow::bail!("--seconds must be finite, > 0 and ≤ 3600");
    }
    let report =
        run_dds(Duration::from_secs_f64(args.seconds), args.domain).context("DDS bench")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "state → command, µs ({} s per link)       p50      p99    p99.9      max   states/s",
        report.seconds
    );
    let row = |name: &str, l: &LinkLatency| {
        let q = &l.state_to_command;
        println!(
            "{name:<38} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>10.0}   ({} samples)",
            q.p50_us, q.p99_us, q.p999_us, q.max_us, l.state_hz, q.count
        );
    };
    row("Go2 DDS: sample received → Move", &report.go2_dds);
    row("Go1 UDP: HighState received → HighCmd", &report.go1_udp);
    Ok(())
}
