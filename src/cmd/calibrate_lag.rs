//! `tandem calibrate lag --trial DIR/NAME`: the robot's lag τ̂ measured
//! from a recorded back-and-forth drive ([`tandem_core::barrier::lag_fit`]:
//! the yaw rate commanded against the heading the robot reported, read
//! from the trial's MCAP), printed with its spread and optionally written
//! as a parameter patch for `PATCH /api/params`, `--params`, or `tandem
//! calibrate bap --tau-hat`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use tandem_core::barrier::lag_fit::fit_lag;
use tandem_server::recorder::drive_log::read_lag_ticks;

/// `tandem calibrate lag`.
#[derive(Debug, Args)]
pub struct LagArgs {
    /// The trial: `DIR/NAME` (its `NAME.mcap` is read), or an MCAP path.
    #[arg(long, value_name = "DIR/NAME")]
    pub trial: PathBuf,
    /// Where to write `{"tau_hat": …}` (the estimate on its safe side).
    #[arg(long, value_name = "lag.json")]
    pub output: Option<PathBuf>,
}

/// `DIR/NAME` → `DIR/NAME.mcap`; a path ending in `.mcap` as it is.
fn mcap_path(trial: &Path) -> PathBuf {
    let text = trial.to_string_lossy();
    let stem = text.strip_suffix(".trial.json").unwrap_or(&text);
    if Path::new(stem).extension().is_some_and(|e| e == "mcap") {
        PathBuf::from(stem)
    } else {
        PathBuf::from(format!("{stem}.mcap"))
    }
}

/// Runs the fit and prints it.
///
/// # Errors
/// An unreadable trial, or a drive the fit refuses (nothing written).
pub fn run(args: &LagArgs) -> anyhow::Result<()> {
    let path = mcap_path(&args.trial);
    let ticks = read_lag_ticks(&path).with_context(|| format!("reading {}", path.display()))?;
    let fit = fit_lag(&ticks).map_err(|e| {
        anyhow::anyhow!(
            "lag fit of {}: {e}; nothing written (docs/hardware.md, \"Calibrating the barrier\")",
            path.display()
        )
    })?;
    println!(
        "robot lag over {:.1} s ({} ticks, {} reversals): tau_hat = {:.4} s, spread {:.4} s over {} half-cycles (SE {:.4} s), gain {:.3}, R² = {:.4}; applied on the safe side: tau_hat = {:.4} s",
        fit.duration_s,
        ticks.len(),
        fit.reversals,
        fit.tau_hat_s,
        fit.spread_s,
        fit.segments.len(),
        fit.standard_error_s,
        fit.gain,
        fit.r_squared,
        fit.tau_safe_s
    );
    if let Some(out) = &args.output {
        let patch = serde_json::json!({ "tau_hat": fit.tau_safe_s });
        std::fs::write(out, format!("{patch:#}\n"))
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
