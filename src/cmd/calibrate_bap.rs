//! `tandem calibrate bap --trial DIR/NAME`: ŝ, b̂, τ̂ of the predictive BAP
//! fitted to a recorded trial's log CSV
//! ([`tandem_core::barrier::calibration`]), printed and optionally written as a
//! parameter patch for `PATCH /api/params` or `--params`.

use std::fs::File;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use tandem_core::barrier::calibration_log::{LogFit, LogFitError, fit_log, safe_side};

/// `tandem calibrate bap`.
#[derive(Debug, Args)]
pub struct BapArgs {
    /// The trial: `DIR/NAME` (its `NAME.csv` is read), or any log CSV of
    /// DESIGN §6 with `dt(sec)` (a `tandem sim` log).
    #[arg(long, value_name = "DIR/NAME")]
    pub trial: PathBuf,
    /// Where to write `{"s_hat": …, "b_hat": …, "tau_hat": …}` (ŝ and b̂
    /// on their safe side, two standard errors up and down).
    #[arg(long, value_name = "params.json")]
    pub output: Option<PathBuf>,
    /// The robot's lag τ̂ (s), when known from its own response to a
    /// command: ŝ, b̂ are fitted at it. Without it τ̂ is the one of
    /// 0.002 s, 0.01 … 0.4 s that explains the chambers best, which a
    /// person whose hold has dynamics of its own can mislead
    /// (docs/experiments.md).
    #[arg(long, value_name = "S")]
    pub tau_hat: Option<f64>,
}

/// `DIR/NAME` → `DIR/NAME.csv`; a path ending in `.csv` as it is.
fn csv_path(trial: &Path) -> PathBuf {
    let text = trial.to_string_lossy();
    let stem = text.strip_suffix(".trial.json").unwrap_or(&text);
    if Path::new(stem).extension().is_some_and(|e| e == "csv") {
        PathBuf::from(stem)
    } else {
        PathBuf::from(format!("{stem}.csv"))
    }
}

/// Runs the fit and prints it.
///
/// # Errors
/// An unreadable log, a missing column, or a run the fit cannot use.
pub fn run(args: &BapArgs) -> anyhow::Result<()> {
    let path = csv_path(&args.trial);
    let file = File::open(&path).with_context(|| format!("opening {}", path.display()))?;
    // A fit outside the parameters' envelopes (their own rules, the ones
    // PATCH /api/params applies), of the wrong sign, or that explains
    // little is no model of this cup: refused, nothing written, rather than
    // clamped into a patch that would drive the barrier.
    let LogFit { fit, ticks } = match fit_log(file, args.tau_hat) {
        Ok(fit) => fit,
        Err(LogFitError::TauHat(rule)) => {
            anyhow::bail!(
                "--tau-hat {}: `tau_hat` {rule}; nothing fitted",
                args.tau_hat.unwrap_or(f64::NAN)
            )
        }
        Err(e @ LogFitError::Refused { .. }) => anyhow::bail!(
            "BAP fit of {} is not a model of the cup: {e}; give --tau-hat if the robot's lag is known; nothing written",
            path.display()
        ),
        Err(e) => return Err(e).with_context(|| format!("BAP fit of {}", path.display())),
    };
    let (s_hat, b_hat) = safe_side(&fit);
    println!(
        "predictive BAP fit over {} samples ({ticks} ticks): s_hat = {:.1} ± {:.1} N/rad, b_hat = {:.2} ± {:.2} N·s/rad, tau_hat = {:.3} s, R² = {:.4}; on the safe side: s_hat = {s_hat:.1}, b_hat = {b_hat:.2}",
        fit.samples,
        fit.s_hat,
        fit.standard_errors[0],
        fit.b_hat,
        fit.standard_errors[1],
        fit.tau_hat,
        fit.r_squared
    );
    if let Some(out) = &args.output {
        let patch = serde_json::json!({
            "s_hat": s_hat,
            "b_hat": b_hat,
            "tau_hat": fit.tau_hat,
        });
        std::fs::write(out, format!("{patch:#}\n"))
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
