//! `tandem-dev`: the developers' commands, run from a checkout
//! (`cargo run -p tandem-dev -- bench ui …`), never installed with
//! `tandem`. The benches measure the dashboard from outside, in headless
//! Chromium or under Xvfb, against `tandem serve` child processes of a
//! built `tandem` binary ([`tandem_bin`] says which).

use clap::{Args, Parser, Subcommand};

mod bench;
mod cmd;
mod tandem_bin;

/// Tandem's developer tools (not part of the installed `tandem`).
#[derive(Debug, Parser)]
#[command(name = "tandem-dev", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Measure the dashboard: in a browser (`bench ui`) or its manual
    /// drive's latency (`bench drive`).
    Bench(BenchArgs),
}

/// `tandem-dev bench …`.
#[derive(Debug, Args)]
struct BenchArgs {
    #[command(subcommand)]
    what: BenchCommand,
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// The dashboard in headless Chromium: frames/s, staleness, loss.
    Ui(cmd::bench_ui::UiBenchArgs),
    /// Manual drive: key press → HighCmd latency from a console.
    Drive(cmd::bench_drive::DriveBenchArgs),
}

fn main() -> anyhow::Result<()> {
    let Command::Bench(bench) = Cli::parse().command;
    match bench.what {
        BenchCommand::Ui(args) => cmd::bench_ui::run(&args),
        BenchCommand::Drive(args) => cmd::bench_drive::run(&args),
    }
}
