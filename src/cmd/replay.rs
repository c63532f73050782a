//! `tandem replay`: the controller alone over logged sensor samples
//! (DESIGN §6), written as a log CSV; or, with `--trial`, a live trial
//! reproduced exactly (or a what-if of it, [`super::replay_trial`]).

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use tandem_core::logs::format::LogWriter;
use tandem_core::logs::replay::{CONTROL_PERIOD_S, MAX_REPLAY_TICKS, plan, read_samples, replay};

use super::controller_args::ControllerArgs;

/// Arguments of `tandem replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// Log CSV with time(sec), f_x(N), f_y(N), tau_z(Nm), f_1(N)…f_4(N).
    #[arg(
        long,
        value_name = "IN.csv",
        required_unless_present = "trial",
        conflicts_with = "trial"
    )]
    pub input: Option<PathBuf>,
    /// A live trial, `DIR/NAME` (its NAME.csv and NAME.trial.json): every
    /// tick replayed as the loop ran it. With --params, --bap or --damping
    /// a what-if: one JSON object comparing recorded and replayed outcomes
    /// on stdout (a sim trial closed loop against its simulated world and
    /// scripted person; a go1 trial open loop on the recorded forces).
    #[arg(long, value_name = "DIR/NAME")]
    pub trial: Option<PathBuf>,
    /// Where to write the replayed log CSV (required without --trial's
    /// what-if).
    #[arg(long, value_name = "OUT.csv")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub controller: ControllerArgs,
    /// Control period (s), 1e-5 … 1.
    #[arg(long, default_value_t = CONTROL_PERIOD_S)]
    pub dt: f64,
    /// Most ticks to run: an input whose time span needs more at --dt is
    /// refused before anything is written (default: 24 h of 2 ms ticks).
    #[arg(long, value_name = "N", default_value_t = MAX_REPLAY_TICKS,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub max_ticks: u64,
}

/// Runs the replay and reports the tick count on stderr. Every check (the
/// parameters, `--dt`, the tick limit) runs before the output is created,
/// so a refused replay writes nothing.
///
/// # Errors
/// Unreadable or invalid input, invalid parameters, a `--dt` or span out of
/// bounds, or an unwritable output.
pub fn run(args: &ReplayArgs) -> anyhow::Result<()> {
    if let Some(trial) = &args.trial {
        return super::replay_trial::run(trial, args.output.as_deref(), &args.controller);
    }
    let (Some(input), Some(output)) = (&args.input, &args.output) else {
        anyhow::bail!("`--input` and `--output` are required without `--trial`");
    };
    let params = args.controller.params()?;
    params.validate().context("parameters")?;
    let file = File::open(input).with_context(|| format!("opening input {}", input.display()))?;
    let samples =
        read_samples(BufReader::new(file)).with_context(|| format!("input {}", input.display()))?;
    plan(&samples, args.dt, args.max_ticks).with_context(|| {
        format!(
            "input {} (--dt sets `dt`, --max-ticks sets `max_ticks`)",
            input.display()
        )
    })?;
    let out =
        File::create(output).with_context(|| format!("creating output {}", output.display()))?;
    let mut writer = LogWriter::new(BufWriter::new(out))?;
    let mut io_error = None;
    let ticks = replay(&samples, params, args.dt, args.max_ticks, |row| {
        if io_error.is_none() {
            io_error = writer.write_row(row).err();
        }
    })
    .context("replay")?;
    if let Some(e) = io_error {
        return Err(e).with_context(|| format!("writing {}", output.display()));
    }
    writer
        .into_inner()
        .with_context(|| format!("writing {}", output.display()))?;
    eprintln!("replayed {ticks} ticks into {}", output.display());
    Ok(())
}
