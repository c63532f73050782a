//! `tandem sim`: one scripted experiment in the simulator (DESIGN §7),
//! written as a log CSV (DESIGN §6), its metrics as one JSON object on
//! stdout.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::params::{DampingMode, Params, ParamsParseError};
use tandem_core::sim::{
    RunLogError, RunSpec, Scenario, ScenarioKind, ScenarioParseError, write_run_log,
};

use super::controller_args::{ControllerArgs, OnOff};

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
    /// The run these flags describe, as a [`RunSpec`]: the scenario file is
    /// its `scenario_overrides`, the parameter file its `params`, each flag
    /// its top-level switch. `tandem sim`, `POST /api/experiments` and
    /// Python's `tandem.sim` then resolve it with the one function,
    /// [`RunSpec::resolve`] (defaults, then the files, then the flags).
    ///
    /// # Errors
    /// An unreadable file, or one that is not a patch (malformed JSON, an
    /// unknown key, a wrong type), naming the file.
    pub fn spec(&self) -> anyhow::Result<RunSpec> {
        let mut spec = RunSpec::new(self.scenario.into());
        if let Some(path) = &self.scenario_file {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading scenario file {}", path.display()))?;
            spec.scenario_overrides = serde_json::from_str(&text)
                .map_err(ScenarioParseError::Json)
                .with_context(|| format!("scenario file {}", path.display()))?;
        }
        if let Some(path) = &self.controller.params {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("reading parameter file {}", path.display()))?;
            spec.params = serde_json::from_str(&text)
                .map_err(ParamsParseError::Json)
                .with_context(|| format!("parameter file {}", path.display()))?;
        }
        spec.bap = self.controller.bap.map(|b| b == OnOff::On);
        spec.damping_mode = self.controller.damping.map(DampingMode::from);
        spec.sensor_hz = self.sensor_hz;
        spec.duration_s = self.duration;
        Ok(spec)
    }

    /// The validated scenario and parameters: [`Self::spec`] resolved.
    ///
    /// # Errors
    /// As [`Self::spec`], or a resolved value breaking its rule, named by
    /// its place (`params.k1` from the parameter file, `sensor_hz` from
    /// `--sensor-hz`, `scenario_overrides.lever_m` from the scenario file).
    pub fn resolve(&self) -> anyhow::Result<(Scenario, Params)> {
        let spec = self.spec()?;
        spec.resolve().map_err(|e| {
            let from = if e.field.starts_with("params.") {
                self.controller
                    .params
                    .as_ref()
                    .map(|p| format!("parameter file {}", p.display()))
            } else if e.field.starts_with("scenario_overrides.") {
                self.scenario_file
                    .as_ref()
                    .map(|p| format!("scenario file {}", p.display()))
            } else {
                Some("--sensor-hz sets `sensor_hz`, --duration sets `duration_s`".to_owned())
            };
            let e = anyhow::Error::new(e);
            match from {
                Some(from) => e.context(from),
                None => e,
            }
        })
    }
}

/// Runs the scenario, writes the log and prints the metrics.
///
/// # Errors
/// Invalid scenario or parameters (before the output is created), or an
/// unwritable output.
pub fn run(args: &SimArgs) -> anyhow::Result<()> {
    let (scenario, params) = args.resolve()?;
    let out = File::create(&args.output)
        .with_context(|| format!("creating output {}", args.output.display()))?;
    let (_, metrics) =
        write_run_log(&scenario, params, BufWriter::new(out)).map_err(|e| match e {
            RunLogError::Io(e) => {
                anyhow::Error::new(e).context(format!("writing {}", args.output.display()))
            }
            e @ RunLogError::Sim(_) => anyhow::Error::new(e).context("simulation"),
        })?;
    let json = serde_json::to_string(&metrics).context("metrics as JSON")?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "{json}").context("writing metrics to stdout")?;
    Ok(())
}
