//! `tandem calibrate bias|scale`: the MIGHTY calibration fits of DESIGN §4
//! (paper Remark 2) from recorded raw pressures, written as calibration JSON;
//! `tandem calibrate bap`: the predictive BAP's constants; `tandem
//! calibrate lag`: the robot's lag.

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Args, Subcommand};
use tandem_core::mighty::calibration::{fit_bias, fit_scale};
use tandem_core::mighty::pressure_csv::read_pressures;
use tandem_core::mighty::{Calibration, Pressures};
use tandem_server::links::calibration_file;

/// Arguments of `tandem calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    #[command(subcommand)]
    pub step: CalibrateStep,
}

/// The two steps, bias first.
#[derive(Debug, Subcommand)]
pub enum CalibrateStep {
    /// Fit the bias lines p_i ≈ a_i p_v + b_i from samples with no load.
    Bias(BiasArgs),
    /// Fit the scale c from samples with a known mass on the cup.
    Scale(ScaleArgs),
    /// Fit the predictive BAP's s_hat, b_hat, tau_hat from a recorded trial.
    Bap(super::calibrate_bap::BapArgs),
    /// Measure the robot's lag tau_hat from a recorded back-and-forth drive.
    Lag(super::calibrate_lag::LagArgs),
}

/// `tandem calibrate bias`.
#[derive(Debug, Args)]
pub struct BiasArgs {
    /// Raw pressures with no load (CSV with columns p1…p5, any order).
    #[arg(long, value_name = "noload.csv")]
    pub input: PathBuf,
    /// Where to write the calibration JSON.
    #[arg(long, value_name = "cal.json")]
    pub output: PathBuf,
    /// Calibration to start from (its c, dead-zone and vacuum threshold are
    /// kept); the authors' constants by default.
    #[arg(long, value_name = "cal.json")]
    pub base: Option<PathBuf>,
}

/// `tandem calibrate scale`.
#[derive(Debug, Args)]
pub struct ScaleArgs {
    /// Raw pressures with the mass on the cup (CSV with columns p1…p5).
    #[arg(long, value_name = "weight.csv")]
    pub input: PathBuf,
    /// The known mass, kg, shared equally by the four chambers.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub mass: f64,
    /// Calibration holding the bias (from `calibrate bias`); the authors'
    /// constants by default. Its other fields are kept.
    #[arg(long, value_name = "cal.json")]
    pub bias: Option<PathBuf>,
    /// Where to write the calibration JSON.
    #[arg(long, value_name = "cal.json")]
    pub output: PathBuf,
}

/// Runs a calibration step and prints the fit.
///
/// # Errors
/// Unreadable or invalid input, a fit that cannot be made, or an unwritable output.
pub fn run(args: &CalibrateArgs) -> anyhow::Result<()> {
    match &args.step {
        CalibrateStep::Bias(a) => bias(a),
        CalibrateStep::Scale(a) => scale(a),
        CalibrateStep::Bap(a) => super::calibrate_bap::run(a),
        CalibrateStep::Lag(a) => super::calibrate_lag::run(a),
    }
}

/// Samples with the vacuum held; lost-vacuum rows are no part of either fit.
fn held_samples(path: &Path, cal: &Calibration) -> anyhow::Result<Vec<Pressures>> {
    let file = File::open(path).with_context(|| format!("opening input {}", path.display()))?;
    let all = read_pressures(BufReader::new(file))
        .with_context(|| format!("input {}", path.display()))?;
    let total = all.len();
    let held: Vec<_> = all.into_iter().filter(|p| !cal.vacuum_lost(p)).collect();
    if held.len() < total {
        println!(
            "dropped {} of {total} samples with p_v >= {} (vacuum lost)",
            total - held.len(),
            cal.vacuum_lost_threshold
        );
    }
    Ok(held)
}

fn bias(args: &BiasArgs) -> anyhow::Result<()> {
    let base = calibration_file::load(args.base.as_deref())?;
    let samples = held_samples(&args.input, &base)?;
    let fit =
        fit_bias(&samples).with_context(|| format!("bias fit of {}", args.input.display()))?;
    println!("bias fit over {} samples: p_i = a_i p_v + b_i", fit.samples);
    println!("chamber        a_i            b_i        R²   rms residual");
    for i in 0..4 {
        println!(
            "P{}      {:>10.6} {:>14.6} {:>9.6} {:>14.4}",
            i + 1,
            fit.a[i],
            fit.b[i],
            fit.r_squared[i],
            fit.rms_residual[i]
        );
    }
    let cal = Calibration {
        a: fit.a,
        b: fit.b,
        ..base
    };
    calibration_file::save(&args.output, &cal)?;
    println!("wrote {}", args.output.display());
    Ok(())
}

fn scale(args: &ScaleArgs) -> anyhow::Result<()> {
    let base = calibration_file::load(args.bias.as_deref())?;
    let samples = held_samples(&args.input, &base)?;
    let c = fit_scale(&samples, &base, args.mass).with_context(|| {
        format!(
            "scale fit of {} with --mass {}",
            args.input.display(),
            args.mass
        )
    })?;
    println!(
        "scale fit over {} samples, {} kg: c = {c:.6} N per pressure unit (was {:.6})",
        samples.len(),
        args.mass,
        base.c
    );
    let cal = Calibration { c, ..base };
    calibration_file::save(&args.output, &cal)?;
    println!("wrote {}", args.output.display());
    Ok(())
}
