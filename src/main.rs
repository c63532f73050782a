//! `tandem`: the one binary. It parses the command line and hands each
//! command to its module under `cmd/`; all logic lives in the libraries,
//! but for the benches (`bench/`, which measure the server from outside)
//! and the wiring: `serve` hands the server the dashboard's embedded page
//! (tandem-web), so the server library builds without the wasm step.
//! A bare `tandem` (hence `cargo run --release`) serves.

use clap::{Parser, Subcommand};

mod bench;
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
    /// Export a recorded trial's CSV: the authors' 18 columns
    /// (`--columns authors`, for their MATLAB script) or all of them.
    Export(cmd::export::ExportArgs),
    /// Recorded trials: finish the MCAP of trials whose server died
    /// (`tandem trials repair`).
    Trials(cmd::trials::TrialsArgs),
    /// Fit the MIGHTY calibration from recorded pressures (DESIGN §4).
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// The pre-flight: the robot link, the sensor, the calibration and the
    /// host's loop, checked against their limits (nothing moves).
    Doctor(cmd::doctor::DoctorArgs),
    /// The sign check of a running server's shadow trial: push forward,
    /// pull left, twist clockwise, judged against DESIGN's signs.
    SignCheck(cmd::sign_check::SignCheckArgs),
    /// A stand-in Go1 on a UDP port (DESIGN §5).
    FakeGo1(cmd::fake_go1::FakeGo1Args),
    /// A stand-in Go2 sport service on DDS (Unitree SDK2's topics).
    FakeGo2(cmd::fake_go2::FakeGo2Args),
    /// A stand-in MIGHTY cup on a pseudo-terminal (DESIGN §4).
    FakeMighty(cmd::fake_mighty::FakeMightyArgs),
    /// Measure the server (`tandem bench loop`, `tandem bench flood`,
    /// `tandem bench estop`) or the Go1 link (`tandem bench udp`).
    Bench(cmd::bench::BenchArgs),
    /// Run one of the paper's experiments in the simulator (DESIGN §7):
    /// log CSV to --output, metrics as JSON on stdout.
    Sim(cmd::sim::SimArgs),
    /// Simulate a seeded population of people: the per-person
    /// table as CSV to --output, the summary on stdout.
    Population(cmd::population::PopulationArgs),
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
        Some(Command::Export(args)) => cmd::export::run(&args),
        Some(Command::Bench(args)) => cmd::bench::run(&args),
        Some(Command::Trials(args)) => cmd::trials::run(&args),
        Some(Command::Calibrate(args)) => cmd::calibrate::run(&args),
        Some(Command::Doctor(args)) => cmd::doctor::run(&args),
        Some(Command::SignCheck(args)) => cmd::sign_check::run(&args),
        Some(Command::FakeGo1(args)) => cmd::fake_go1::run(&args),
        Some(Command::FakeGo2(args)) => cmd::fake_go2::run(&args),
        Some(Command::FakeMighty(args)) => cmd::fake_mighty::run(&args),
        Some(Command::Sim(args)) => cmd::sim::run(&args),
        Some(Command::Population(args)) => cmd::population::run(&args),
        #[cfg(feature = "ui")]
        Some(Command::Ui(args)) => cmd::ui::run(&args),
    }
}
