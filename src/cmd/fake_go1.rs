//! `tandem fake-go1`: the stand-in robot on a UDP port (DESIGN §5), for
//! running `tandem serve --backend go1` on one machine.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::go1::CrcForm;
use tandem_standins::fake_go1::{CommandSink, FakeGo1Config, FakeGo1Peer, ReceivedCmd};

/// `--crc plain|encrypted`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CrcArg {
    /// The CRC as computed.
    Plain,
    /// The SDK's "encrypted" form.
    Encrypted,
}

/// Arguments of `tandem fake-go1`.
#[derive(Debug, Args)]
pub struct FakeGo1Args {
    /// Address to listen on (port 0 picks one; the address is printed).
    #[arg(long, default_value = "127.0.0.1:8082")]
    pub listen: SocketAddr,
    /// Velocity-tracking lag, s (0 … 10).
    #[arg(long, default_value_t = 0.1, value_parser = parse_time_constant_s)]
    pub time_constant_s: f64,
    /// Silence after which the robot stands, s (0.01 … 60).
    #[arg(long, default_value_t = 1.0, value_parser = parse_silence_timeout_s)]
    pub silence_timeout_s: f64,
    /// CRC form of the HighStates sent.
    #[arg(long, value_enum, default_value_t = CrcArg::Plain)]
    pub crc: CrcArg,
    /// Corrupt the CRC of every N-th HighState (0: never).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub corrupt_every: u64,
    /// Write every command received as a CSV row (t_s, mode, gait, vx, vy, yaw rate).
    #[arg(long, value_name = "cmds.csv")]
    pub record: Option<PathBuf>,
}

/// A number within `range`, or the rule as a clap error.
fn parse_within(text: &str, range: std::ops::RangeInclusive<f64>) -> Result<f64, String> {
    let x: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if x.is_finite() && range.contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "must be finite and within {} … {} s",
            range.start(),
            range.end()
        ))
    }
}

/// `--time-constant-s`: 0 (tracks at once) to 10 s.
fn parse_time_constant_s(text: &str) -> Result<f64, String> {
    parse_within(text, 0.0..=10.0)
}

/// `--silence-timeout-s`: 10 ms to a minute.
fn parse_silence_timeout_s(text: &str) -> Result<f64, String> {
    parse_within(text, 0.01..=60.0)
}

fn recorder(path: &PathBuf) -> anyhow::Result<CommandSink> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut out = BufWriter::new(file);
    writeln!(
        out,
        "t_s,mode,gait,vx_m_per_s,vy_m_per_s,yaw_speed_rad_per_s"
    )?;
    out.flush()?;
    Ok(Box::new(move |r: &ReceivedCmd| {
        let [vx, vy] = r.cmd.velocity_m_per_s;
        // Flushed per row so a killed stand-in leaves a complete record; a
        // failing disk loses rows, never the robot's replies.
        let _ = writeln!(
            out,
            "{},{},{},{vx},{vy},{}",
            r.at_s, r.cmd.mode.0, r.cmd.gait.0, r.cmd.yaw_speed_rad_per_s
        )
        .and_then(|()| out.flush());
    }))
}

/// Runs the stand-in until killed, printing its address first.
///
/// # Errors
/// The port cannot be bound or the record file cannot be created.
pub fn run(args: &FakeGo1Args) -> anyhow::Result<()> {
    let sink = args.record.as_ref().map(recorder).transpose()?;
    let config = FakeGo1Config {
        listen: args.listen,
        time_constant_s: args.time_constant_s,
        silence_timeout_s: args.silence_timeout_s,
        crc_form: match args.crc {
            CrcArg::Plain => CrcForm::Plain,
            CrcArg::Encrypted => CrcForm::Encrypted,
        },
        corrupt_every: args.corrupt_every,
        ..FakeGo1Config::default()
    };
    let peer = FakeGo1Peer::spawn(config, sink)
        .with_context(|| format!("listening on {}", args.listen))?;
    println!("fake-go1 listening on {}", peer.local_addr());
    std::io::stdout().flush()?;
    let mut last = peer.stats();
    loop {
        std::thread::sleep(Duration::from_secs(5));
        let now = peer.stats();
        if now != last {
            eprintln!(
                "fake-go1: {} commands, {} states sent ({} corrupted), {} bad, {} from another client",
                now.commands,
                now.states_sent,
                now.corrupted_sent,
                now.bad_commands,
                now.other_client
            );
            last = now;
        }
    }
}
