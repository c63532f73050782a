//! `tandem`: the one binary. It parses the command line and hands each
//! command to its module under `cmd/`; all logic lives in the libraries.

use clap::{Parser, Subcommand};

mod cmd;

/// Human–quadruped collaborative object transport (ICRA 2025 controller).
#[derive(Debug, Parser)]
#[command(name = "tandem", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the controller alone over a logged force profile (DESIGN §6).
    Replay(cmd::replay::ReplayArgs),
    /// Fit the MIGHTY calibration from recorded pressures (DESIGN §4).
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// A stand-in Go1 on a UDP port (DESIGN §5).
    FakeGo1(cmd::fake_go1::FakeGo1Args),
    /// A stand-in MIGHTY cup on a pseudo-terminal (DESIGN §4).
    FakeMighty(cmd::fake_mighty::FakeMightyArgs),
    /// Measure the hardware links (UDP round trip and send jitter).
    Bench(cmd::bench::BenchArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Replay(args) => cmd::replay::run(&args),
        Command::Calibrate(args) => cmd::calibrate::run(&args),
        Command::FakeGo1(args) => cmd::fake_go1::run(&args),
        Command::FakeMighty(args) => cmd::fake_mighty::run(&args),
        Command::Bench(args) => cmd::bench::run(&args),
    }
}
