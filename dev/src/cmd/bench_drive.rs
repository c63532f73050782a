//! `tandem-dev bench drive [--rounds 20] [--native] [--bin PATH]
//! [--chromium PATH] [--json]`: manual drive's key press → HighCmd
//! latency, from the page in headless Chromium or, with `--native`, from
//! the native console under Xvfb (needs `xdotool`). See
//! `bench::drive_latency`. Without `--bin` it serves with the `tandem`
//! beside this executable (`crate::tandem_bin`).

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;

use tandem_dev::cdp::find_chromium;

use crate::bench::drive_latency::{Console, bench_drive};
use crate::tandem_bin::tandem_bin;

/// `tandem-dev bench drive`.
#[derive(Debug, Args)]
pub struct DriveBenchArgs {
    /// Rounds: each measures one press of each kind.
    #[arg(long, default_value_t = 20)]
    pub rounds: usize,
    /// The native console under Xvfb instead of the page.
    #[arg(long)]
    pub native: bool,
    /// The `tandem` binary that serves (and draws, with --native);
    /// default: the `tandem` beside this executable.
    #[arg(long, value_name = "PATH")]
    pub bin: Option<PathBuf>,
    /// The Chromium executable (default: $TANDEM_CHROMIUM or `chromium` on PATH).
    #[arg(long, value_name = "PATH")]
    pub chromium: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The `p`-th percentile (nearest rank) of `xs`.
fn percentile(xs: &[f64], p: f64) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((p / 100.0) * v.len() as f64).ceil().max(1.0) as usize;
    v.get(rank - 1).copied().unwrap_or(f64::NAN)
}

/// Runs the bench and prints the figures.
///
/// # Errors
/// No Chromium (or Xvfb/xdotool with --native), or a failed round.
pub fn run(args: &DriveBenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.rounds > 0, "--rounds must be at least 1");
    let bin = tandem_bin(args.bin.as_deref())?;
    eprintln!("serving with {}", bin.display());
    let console = if args.native {
        Console::Native
    } else {
        Console::Browser(
            args.chromium
                .clone()
                .or_else(find_chromium)
                .context("no Chromium: pass --chromium or install chromium")?,
        )
    };
    let l = bench_drive(&bin, &console, args.rounds)?;
    let which = if args.native {
        "native console"
    } else {
        "page (headless Chromium)"
    };
    let row = |xs: &[f64]| {
        serde_json::json!({
            "n": xs.len(),
            "p50_ms": percentile(xs, 50.0),
            "p99_ms": percentile(xs, 99.0),
            "max_ms": percentile(xs, 100.0),
        })
    };
    let report = serde_json::json!({
        "console": which,
        "while_held": row(&l.while_held_ms),
        "from_idle": row(&l.from_idle_ms),
    });
    if args.json {
        println!("{report}");
        return Ok(());
    }
    println!(
        "key press → first moving HighCmd at the stand-in Go1, {which}, {} rounds",
        args.rounds
    );
    for (name, key) in [
        ("W, deadman held", "while_held"),
        ("Shift+W from idle", "from_idle"),
    ] {
        let r = &report[key];
        println!(
            "  {name:<18} p50 {:6.1} ms   p99 {:6.1} ms   max {:6.1} ms",
            r["p50_ms"].as_f64().unwrap_or(f64::NAN),
            r["p99_ms"].as_f64().unwrap_or(f64::NAN),
            r["max_ms"].as_f64().unwrap_or(f64::NAN)
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::percentile;

    #[test]
    fn nearest_rank_percentiles() {
        let xs: Vec<f64> = (1..=20).map(f64::from).collect();
        assert!((percentile(&xs, 50.0) - 10.0).abs() < 1e-12);
        assert!((percentile(&xs, 99.0) - 20.0).abs() < 1e-12);
        assert!((percentile(&[3.0], 50.0) - 3.0).abs() < 1e-12);
    }
}
