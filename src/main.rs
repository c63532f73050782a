//! `tandem`: the one binary. It parses the command line and hands each
//! command to its module under `cmd/`; all logic lives in the libraries.
//! A bare `tandem` (hence `cargo run --release`) serves.

use clap::{Parser, Subcommand};

mod cmd;

/// Human–quadruped collaborative object transport (ICRA 2025 controller).
#[derive(Debug, Parser)]
#[command(name = "tandem", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the server: the 2 ms control loop, the live API and telemetry
    /// (the default command).
    Serve(cmd::serve::ServeArgs),
    /// Run the controller alone over a logged force profile (DESIGN §6).
    Replay(cmd::replay::ReplayArgs),
    /// Measure the server (`tandem bench loop`).
    Bench(cmd::bench::BenchArgs),
    /// Run one of the paper's experiments in the simulator (DESIGN §7):
    /// log CSV to --output, metrics as JSON on stdout.
    Sim(cmd::sim::SimArgs),
    /// Open the dashboard as a native window on a running server.
    #[cfg(feature = "ui")]
    Ui(tandem_ui::native::UiArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        None => cmd::serve::run(&cmd::serve::ServeArgs::default()),
        Some(Command::Serve(args)) => cmd::serve::run(&args),
        Some(Command::Replay(args)) => cmd::replay::run(&args),
        Some(Command::Bench(args)) => cmd::bench::run(&args),
        Some(Command::Sim(args)) => cmd::sim::run(&args),
        #[cfg(feature = "ui")]
        Some(Command::Ui(args)) => cmd::ui::run(&args),
    }
}
