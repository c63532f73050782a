//! `tandem-dev bench ui [--seconds 20] [--bin PATH]… [--rounds 1]
//! [--target ADDR --token T] [--size 1280x720] [--chromium PATH]
//! [--profile DIR] [--native] [--json]`: the dashboard's frames per second,
//! how old the newest drawn tick is, and the telemetry lost, in headless
//! Chromium under SwiftShader. Without `--bin` or `--target` it serves with
//! the `tandem` beside this executable (`crate::tandem_bin`). Several
//! `--bin`s with `--rounds 2` time them A, B, A, B in one invocation, so a
//! busy machine weighs on both alike.

use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use tandem_dev::cdp::find_chromium;

use crate::bench::ui::{ServerSource, UiBenchConfig, bench_ui};
use crate::bench::ui_report::format_report;
use crate::tandem_bin::tandem_bin;

/// `tandem-dev bench ui`.
#[derive(Debug, Args)]
pub struct UiBenchArgs {
    /// Seconds of sampling per run.
    #[arg(long, default_value_t = 20.0)]
    pub seconds: f64,
    /// Seconds between the first telemetry on the page and the sampling.
    #[arg(long, default_value_t = 3.0)]
    pub warmup: f64,
    /// A `tandem` binary to serve with (repeatable; default: the `tandem`
    /// beside this executable, e.g. target/release/tandem).
    #[arg(long = "bin", value_name = "PATH", conflicts_with = "target")]
    pub bins: Vec<PathBuf>,
    /// Runs of each server, interleaved.
    #[arg(long, default_value_t = 1)]
    pub rounds: usize,
    /// A running server to measure instead (nothing is started on it);
    /// needs --token.
    #[arg(long, value_name = "ADDR", requires = "token")]
    pub target: Option<SocketAddr>,
    /// The target's API token.
    #[arg(long, value_name = "T")]
    pub token: Option<String>,
    /// Page size in CSS pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// The Chromium executable (default: $TANDEM_CHROMIUM or `chromium` on PATH).
    #[arg(long, value_name = "PATH")]
    pub chromium: Option<PathBuf>,
    /// Appended to the page's URL after the token (`&k=v…`).
    #[arg(long, default_value = "")]
    pub query: String,
    /// Write a 5 s CPU profile of each run's page into DIR and print its
    /// heaviest functions.
    #[arg(long, value_name = "DIR")]
    pub profile: Option<PathBuf>,
    /// Measure the native console (`tandem ui`) under a private Xvfb
    /// instead of the page (needs Xvfb; each --bin runs its own console,
    /// a --target the one beside this executable).
    #[arg(long, conflicts_with = "profile")]
    pub native: bool,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs the bench and prints the figures on stdout.
///
/// # Errors
/// Bad arguments, no Chromium, or a server or page that did not come up.
pub fn run(a: &UiBenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.seconds.is_finite() && (1.0..=3600.0).contains(&a.seconds),
        "--seconds must be within 1..=3600"
    );
    anyhow::ensure!(
        a.warmup.is_finite() && (0.0..=600.0).contains(&a.warmup),
        "--warmup must be within 0..=600"
    );
    anyhow::ensure!(
        (1..=20).contains(&a.rounds),
        "--rounds must be within 1..=20"
    );
    let (width, height) = a
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .filter(|&(w, h)| (200..=7680).contains(&w) && (200..=4320).contains(&h))
        .context("--size must be WIDTHxHEIGHT, 200..=7680 by 200..=4320")?;
    let chromium = match (a.native, a.chromium.clone().or_else(find_chromium)) {
        (_, Some(path)) => path,
        (true, None) => PathBuf::new(), // not used
        (false, None) => anyhow::bail!("no Chromium: install `chromium` or pass --chromium PATH"),
    };
    let servers = match (a.target, &a.token) {
        (Some(addr), Some(token)) => vec![ServerSource::Remote {
            addr,
            token: token.clone(),
        }],
        _ if a.bins.is_empty() => vec![ServerSource::Bin(tandem_bin(None)?)],
        _ => a.bins.iter().cloned().map(ServerSource::Bin).collect(),
    };
    let console_bin = match a.target {
        Some(_) if a.native => Some(tandem_bin(None)?),
        _ => None,
    };
    let config = UiBenchConfig {
        servers,
        rounds: a.rounds,
        seconds: a.seconds,
        warmup_s: a.warmup,
        width,
        height,
        chromium,
        profile: a.profile.clone(),
        query: a.query.clone(),
        native: a.native,
        console_bin,
    };
    let reports = bench_ui(&config)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&reports)?);
    } else {
        print!("{}", format_report(&reports));
    }
    Ok(())
}
