//! `tandem replay`: the controller alone over logged sensor samples
//! (DESIGN §6), written as a log CSV.

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use tandem_core::log_csv::LogWriter;
use tandem_core::replay::{CONTROL_PERIOD_S, MAX_REPLAY_TICKS, plan, read_samples, replay};

use super::controller_args::ControllerArgs;

/// Arguments of `tandem replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// Log CSV with time(sec), f_x(N), f_y(N), tau_z(Nm), f_1(N)…f_4(N).
    #[arg(long, value_name = "IN.csv")]
    pub input: PathBuf,
    /// Where to write the replayed log CSV.
    #[arg(long, value_name = "OUT.csv")]
    pub output: PathBuf,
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
    let params = args.controller.params()?;
    params.validate().context("parameters")?;
    let file = File::open(&args.input)
        .with_context(|| format!("opening input {}", args.input.display()))?;
    let samples = read_samples(BufReader::new(file))
        .with_context(|| format!("input {}", args.input.display()))?;
    plan(&samples, args.dt, args.max_ticks).with_context(|| {
        format!(
            "input {} (--dt sets `dt`, --max-ticks sets `max_ticks`)",
            args.input.display()
        )
    })?;
    let out = File::create(&args.output)
        .with_context(|| format!("creating output {}", args.output.display()))?;
    let mut writer = LogWriter::new(BufWriter::new(out))?;
    let mut io_error = None;
    let ticks = replay(&samples, params, args.dt, args.max_ticks, |row| {
        if io_error.is_none() {
            io_error = writer.write_row(row).err();
        }
    })
    .context("replay")?;
    if let Some(e) = io_error {
        return Err(e).with_context(|| format!("writing {}", args.output.display()));
    }
    writer
        .into_inner()
        .with_context(|| format!("writing {}", args.output.display()))?;
    eprintln!("replayed {ticks} ticks into {}", args.output.display());
    Ok(())
}
