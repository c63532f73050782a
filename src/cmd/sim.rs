//! `tandem sim`: one scripted experiment in the simulator (DESIGN §7),
//! written as a log CSV (DESIGN §6), its metrics as one JSON object on
//! stdout.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::log_csv::LogWriter;
use tandem_core::sim::{Scenario, ScenarioKind, run_scenario};

use super::controller_args::ControllerArgs;

/// `--scenario translate|arc`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ScenarioArg {
    /// Move the object along the robot's initial x axis, then hold.
    Translate,
    /// Carry the object around the robot, then hold.
    Arc,
}

impl From<ScenarioArg> for ScenarioKind {
    fn from(s: ScenarioArg) -> Self {
        match s {
            ScenarioArg::Translate => Self::Translate,
            ScenarioArg::Arc => Self::Arc,
        }
    }
}

/// Arguments of `tandem sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Which of the paper's experiments the simulated person performs.
    #[arg(long, value_enum)]
    pub scenario: ScenarioArg,
    /// Flat JSON object with any scenario keys (DESIGN §7, docs/simulation.md),
    /// laid over the scenario's defaults.
    #[arg(long, value_name = "S.json")]
    pub scenario_file: Option<PathBuf>,
    #[command(flatten)]
    pub controller: ControllerArgs,
    /// Sensor sampling rate in Hz (overrides the file; the paper's is 10).
    #[arg(long, value_name = "N")]
    pub sensor_hz: Option<f64>,
    /// Length of the run in seconds (overrides the file).
    #[arg(long, value_name = "S")]
    pub duration: Option<f64>,
    /// Where to write the log CSV.
    #[arg(long, value_name = "run.csv")]
    pub output: PathBuf,
}

impl SimArgs {
    /// The validated scenario: defaults of the kind, then the file, then
    /// the flags.
    ///
    /// # Errors
    /// An unreadable or invalid scenario file, or a flag breaking its rule.
    pub fn scenario(&self) -> anyhow::Result<Scenario> {
        let mut scenario = Scenario::new(self.scenario.into());
        if let Some(path) = &self.scenario_file {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading scenario file {}", path.display()))?;
            scenario = scenario
                .patched_from_json(&text)
                .with_context(|| format!("scenario file {}", path.display()))?;
        }
        if let Some(hz) = self.sensor_hz {
            scenario.sensor_hz = hz;
        }
        if let Some(s) = self.duration {
            scenario.duration_s = s;
        }
        scenario
            .validate()
            .context("--sensor-hz sets `sensor_hz`, --duration sets `duration_s`")?;
        Ok(scenario)
    }
}

/// Runs the scenario, writes the log and prints the metrics.
///
/// # Errors
/// Invalid scenario or parameters, or an unwritable output.
pub fn run(args: &SimArgs) -> anyhow::Result<()> {
    let scenario = args.scenario()?;
    let params = args.controller.params()?;
    let out = File::create(&args.output)
        .with_context(|| format!("creating output {}", args.output.display()))?;
    let mut writer = LogWriter::new(BufWriter::new(out))
        .with_context(|| format!("writing {}", args.output.display()))?;
    let mut io_error = None;
    let metrics = run_scenario(&scenario, params, |row, _| {
        if io_error.is_none() {
            io_error = writer.write_row(row).err();
        }
    })
    .context("simulation")?;
    if let Some(e) = io_error {
        return Err(e).with_context(|| format!("writing {}", args.output.display()));
    }
    writer
        .into_inner()
        .with_context(|| format!("writing {}", args.output.display()))?;
    let json = serde_json::to_string(&metrics).context("metrics as JSON")?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{json}").context("writing metrics to stdout")?;
    Ok(())
}
