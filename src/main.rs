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
    /// Run one of the paper's experiments in the simulator (DESIGN §7):
    /// log CSV to --output, metrics as JSON on stdout.
    Sim(cmd::sim::SimArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Replay(args) => cmd::replay::run(&args),
        Command::Sim(args) => cmd::sim::run(&args),
    }
}
