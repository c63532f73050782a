//! Reruns the paper's two experiments in the simulator and draws the
//! figures of docs/experiments.md into docs/img/ (PNG, 1000×600), then
//! prints the tables of that page as Markdown on stdout.
//!
//! `cargo run --release --example experiments` (from the repository root).

mod batch;
mod figures;
mod passivity;
mod plot;
mod study;

use anyhow::Context;
use plotters::style::{FontStyle, register_font};
use tandem_core::admittance::TickOutput;
use tandem_core::params::{DampingMode, Params};
use tandem_core::sim::{Metrics, Scenario, run_scenario};

/// A subset of DejaVu Sans (Bitstream Vera licence, examples/fonts/).
const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans-subset.ttf");
const IMG_DIR: &str = "docs/img";
const SIZE: (u32, u32) = (1000, 600);
const DT: f64 = 0.002;

/// One tick as the figures need it.
#[derive(Clone, Copy)]
struct Point {
    t: f64,
    tick: TickOutput,
}

fn record(scenario: &Scenario, params: Params) -> anyhow::Result<(Vec<Point>, Metrics)> {
    let mut points = Vec::new();
    let metrics = run_scenario(scenario, params, |row, _| {
        points.push(Point {
            t: row.time_s,
            tick: row.tick,
        });
    })?;
    Ok((points, metrics))
}

/// The paper's translation experiment: ζ ∈ [0.4, 1.5], BAP on (paper §V).
fn translation_params(mode: DampingMode) -> Params {
    Params {
        zeta_low: 0.4,
        zeta_high: 1.5,
        damping_mode: mode,
        ..Params::default()
    }
}

fn bap(on: bool) -> Params {
    Params {
        bap: on,
        ..Params::default()
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "—".to_owned(), |v| format!("{v:.2}"))
}

fn main() -> anyhow::Result<()> {
    register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow::anyhow!("the shipped font does not parse"))?;
    std::fs::create_dir_all(IMG_DIR).with_context(|| format!("creating {IMG_DIR}"))?;
    let mut out = String::new();
    out.push_str("## Translation\n\n");
    figures::translation(&mut out).context("translation figure")?;
    out.push_str("\n## Arc\n\n");
    figures::arc(&mut out).context("arc figure")?;
    out.push_str("\n## Sensor rate × walking speed\n\n");
    study::study(&mut out).context("study")?;
    out.push_str("\nShortest arc time held (every slower arc held too):\n\n");
    study::fastest_held(&mut out).context("fastest arc")?;
    out.push_str("\n## Passivity\n\n");
    passivity::passivity(&mut out).context("passivity")?;
    out.push_str("\n## Batch\n\n");
    batch::batch(&mut out).context("batch")?;
    print!("{out}");
    Ok(())
}
