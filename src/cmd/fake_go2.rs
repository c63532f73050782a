//! `tandem fake-go2`: a stand-in Go2 sport service on DDS (Unitree SDK2's
//! topics and messages), for running `tandem serve --backend go2`, or a
//! program on Unitree's SDK, on one machine. It tracks Move with a
//! first-order lag and drops to zero when no fresh Move came for
//! `--move-timeout-s` (default 0.5 s: the stand-in's own rule; a real
//! Go2's is not documented, and Tandem never relies on one).
//! `--record` writes every request taken as a CSV row.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use tandem_server::config::go2::MAX_DOMAIN;
use tandem_standins::fake_go2::{FakeGo2Config, FakeGo2Peer, TakenRequest, api_name};

/// Arguments of `tandem fake-go2`.
#[derive(Debug, Args)]
pub struct FakeGo2Args {
    /// The DDS domain (the Go2's is 0).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=i64::from(MAX_DOMAIN)))]
    pub domain: u16,
    /// The interface to appear on: an address, or `any` (default
    /// 127.0.0.1: loopback only, so a stand-in never shows on a lab's
    /// network beside a real Go2).
    #[arg(long, default_value = "127.0.0.1", value_name = "ADDR")]
    pub interface: String,
    /// State rate, Hz (1 … 1000).
    #[arg(long, default_value_t = 500.0, value_parser = parse_rate_hz)]
    pub rate_hz: f64,
    /// Velocity-tracking lag, s (0 … 10).
    #[arg(long, default_value_t = 0.1, value_parser = parse_time_constant_s)]
    pub time_constant_s: f64,
    /// No fresh Move for this long → the robot's target velocity is zero,
    /// s (0.01 … 60).
    #[arg(long, default_value_t = 0.5, value_parser = parse_move_timeout_s)]
    pub move_timeout_s: f64,
    /// Publish no state (a robot whose sport service is down).
    #[arg(long)]
    pub silent: bool,
    /// Write every request taken as a CSV row (t_s, id, api_id, api,
    /// noreply, parameter).
    #[arg(long, value_name = "requests.csv")]
    pub record: Option<PathBuf>,
}

fn parse_within(
    text: &str,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) -> Result<f64, String> {
    let x: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if x.is_finite() && range.contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "must be finite and within {} … {} {unit}",
            range.start(),
            range.end()
        ))
    }
}

fn parse_rate_hz(text: &str) -> Result<f64, String> {
    parse_within(text, 1.0..=1000.0, "Hz")
}

fn parse_time_constant_s(text: &str) -> Result<f64, String> {
    parse_within(text, 0.0..=10.0, "s")
}

fn parse_move_timeout_s(text: &str) -> Result<f64, String> {
    parse_within(text, 0.01..=60.0, "s")
}

/// A CSV text cell: quoted, inner quotes doubled.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\""))
}

/// Runs the stand-in until killed, saying it is ready first.
///
/// # Errors
/// DDS refused an entity, or the record file cannot be created.
pub fn run(args: &FakeGo2Args) -> anyhow::Result<()> {
    let sink = match &args.record {
        Some(path) => {
            let file =
                File::create(path).with_context(|| format!("creating {}", path.display()))?;
            let mut out = BufWriter::new(file);
            writeln!(out, "t_s,id,api_id,api,noreply,parameter")?;
            out.flush()?;
            Some(Box::new(move |r: &TakenRequest| {
                let h = &r.request.header;
                // Flushed per row: a killed stand-in leaves a complete record.
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{}",
                    r.at_s,
                    h.identity.id,
                    h.identity.api_id,
                    api_name(&r.request),
                    h.policy.noreply,
                    quoted(&r.request.parameter)
                )
                .and_then(|()| out.flush());
            }) as tandem_standins::fake_go2::RequestSink)
        }
        None => None,
    };
    let peer = FakeGo2Peer::spawn(
        &FakeGo2Config {
            domain: args.domain,
            only_networks: if args.interface == "any" {
                Vec::new()
            } else {
                vec![args.interface.parse().with_context(|| {
                    format!("--interface {}: an IP address or `any`", args.interface)
                })?]
            },
            rate_hz: args.rate_hz,
            time_constant_s: args.time_constant_s,
            move_timeout_s: args.move_timeout_s,
            silent: args.silent,
        },
        sink,
    )?;
    println!("fake-go2 serving sport on DDS domain {}", args.domain);
    std::io::stdout().flush()?;
    let mut last = 0;
    loop {
        std::thread::sleep(Duration::from_secs(5));
        let now = peer.requests();
        if now != last {
            eprintln!("fake-go2: {now} requests taken");
            last = now;
        }
    }
}
