//! A population's result: one row per person (their index and
//! drawn values, then the `tandem sim` metrics flattened: `effort.energy_j`,
//! `final_pose.0`), written as CSV by `tandem population --output` and
//! handed to Python column by column, and its summary: the detachment rate
//! with its 95 % Wilson interval, the spread of energy and of peak force.
//!
//! Columns are typed by the metric's type (a float stays a float even
//! where it is whole, `null` is a missing float), and floats print in
//! Rust's shortest exact form with a decimal point (`{:?}`: `10.0`,
//! `1e-7`), so a CSV reader with round-trip parsing gets every bit back.

use std::io::Write;

use serde::{Deserialize, Serialize};

use super::metrics::Metrics;
use super::population::Person;

/// One typed column.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Floats; a missing value (`null` metric) is NaN.
    Float(Vec<f64>),
    /// Integers (the person index, counts).
    Int(Vec<u64>),
    /// Flags.
    Bool(Vec<bool>),
}

/// One cell before typing.
#[derive(Debug, Clone, Copy)]
enum Cell {
    F(f64),
    Opt(Option<f64>),
    U(u64),
    B(bool),
}

/// One person's row as (column, cell) pairs: `person`, the draws, then the
/// metrics in the order `tandem sim` prints them, nested keys dotted (a
/// test checks that every key of the metrics' JSON is here).
fn row(p: &Person, m: &Metrics) -> Vec<(&'static str, Cell)> {
    use Cell::{B, F, Opt, U};
    let d = p.draws;
    let e = m.effort;
    vec![
        ("person", U(p.person as u64)),
        ("person_stiffness_n_per_m", F(d.person_stiffness_n_per_m)),
        ("person_damping_ns_per_m", F(d.person_damping_ns_per_m)),
        ("lever_m", F(d.lever_m)),
        ("move_time_s", F(d.move_time_s)),
        ("distance_m", F(d.distance_m)),
        ("angle_deg", F(d.angle_deg)),
        ("robot_lag_s", F(d.robot_lag_s)),
        ("sensor_hz", F(d.sensor_hz)),
        ("energy_j", F(m.energy_j)),
        ("detached", B(m.detached)),
        ("detached_at_s", Opt(m.detached_at_s)),
        ("min_chamber_force_n", F(m.min_chamber_force_n)),
        ("min_f_m_n", F(m.min_f_m_n)),
        ("settle_time_s", Opt(m.settle_time_s)),
        ("overshoot_m", F(m.overshoot_m)),
        ("final_pose.0", F(m.final_pose[0])),
        ("final_pose.1", F(m.final_pose[1])),
        ("final_pose.2", F(m.final_pose[2])),
        ("peak_speed", F(m.peak_speed)),
        ("effort.energy_j", F(e.energy_j)),
        ("effort.peak_force_n", F(e.peak_force_n)),
        ("effort.peak_moment_nm", F(e.peak_moment_nm)),
        ("effort.rms_jerk_xy", F(e.rms_jerk_xy)),
        ("effort.rms_jerk_z", F(e.rms_jerk_z)),
        ("effort.power_sign_changes", U(e.power_sign_changes)),
        ("effort.time_in_barrier_s", F(e.time_in_barrier_s)),
        ("effort.min_f_m_n", F(e.min_f_m_n)),
        ("effort.min_f_i_n", F(e.min_f_i_n)),
        ("effort.detached", B(e.detached)),
        ("effort.detached_at_s", Opt(e.detached_at_s)),
    ]
}

/// The table of `people` with their `metrics` (same order, same length):
/// column names and typed columns.
#[must_use]
pub fn table(people: &[Person], metrics: &[Metrics]) -> Vec<(String, Column)> {
    let rows: Vec<_> = people.iter().zip(metrics).map(|(p, m)| row(p, m)).collect();
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    first
        .iter()
        .enumerate()
        .map(|(j, (name, kind))| {
            let cells = rows.iter().map(|r| r[j].1);
            let column = match kind {
                Cell::U(_) => Column::Int(
                    cells
                        .map(|c| if let Cell::U(x) = c { x } else { 0 })
                        .collect(),
                ),
                Cell::B(_) => Column::Bool(cells.map(|c| matches!(c, Cell::B(true))).collect()),
                Cell::F(_) | Cell::Opt(_) => Column::Float(
                    cells
                        .map(|c| match c {
                            Cell::F(x) | Cell::Opt(Some(x)) => x,
                            _ => f64::NAN,
                        })
                        .collect(),
                ),
            };
            ((*name).to_owned(), column)
        })
        .collect()
}

/// Writes `table` as CSV: a header, then one line per person; a missing
/// float is an empty cell, flags are `true`/`false`.
///
/// # Errors
/// The writer's.
pub fn write_table_csv(table: &[(String, Column)], mut out: impl Write) -> std::io::Result<()> {
    let names: Vec<&str> = table.iter().map(|(n, _)| n.as_str()).collect();
    writeln!(out, "{}", names.join(","))?;
    let rows = table.first().map_or(0, |(_, c)| match c {
        Column::Float(v) => v.len(),
        Column::Int(v) => v.len(),
        Column::Bool(v) => v.len(),
    });
    let mut line = String::new();
    for i in 0..rows {
        line.clear();
        for (j, (_, c)) in table.iter().enumerate() {
            if j > 0 {
                line.push(',');
            }
            match c {
                Column::Float(v) if v[i].is_nan() => {}
                Column::Float(v) => line.push_str(&format!("{:?}", v[i])),
                Column::Int(v) => line.push_str(&v[i].to_string()),
                Column::Bool(v) => line.push_str(if v[i] { "true" } else { "false" }),
            }
        }
        writeln!(out, "{line}")?;
    }
    out.flush()
}

/// Mean, spread and quantiles of one metric over the population.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1; 0 for one person).
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// 5th percentile (linear interpolation, as numpy's default).
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

impl Spread {
    /// The spread of `values` (in the people's order: the sums are then
    /// the same in every caller); `None` when empty.
    #[must_use]
    pub fn of(values: &[f64]) -> Option<Self> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let nf = n as f64;
        let mean = values.iter().sum::<f64>() / nf;
        let sd = if n > 1 {
            (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt()
        } else {
            0.0
        };
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let h = (nf - 1.0) * p;
            let lo = h.floor() as usize;
            let hi = (lo + 1).min(n - 1);
            sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
        };
        Some(Self {
            mean,
            sd,
            min: sorted[0],
            p5: q(0.05),
            p50: q(0.5),
            p95: q(0.95),
            max: sorted[n - 1],
        })
    }
}

/// The summary of a population's runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PopulationSummary {
    /// People.
    pub n: usize,
    /// People whose object dropped.
    pub detached: usize,
    /// detached / n.
    pub detachment_rate: f64,
    /// The 95 % Wilson score interval of the rate [lo, hi] (exact-coverage
    /// enough at 0 of n, where the normal interval collapses to [0, 0]).
    pub detachment_ci95: [f64; 2],
    /// E at the end (J): the energy the person put in (`energy_j`).
    pub energy_j: Spread,
    /// Largest |(f_x, f_y)| (N) of the person's wrench (`effort.peak_force_n`).
    pub peak_force_n: Spread,
}

/// The 95 % Wilson score interval of `k` successes in `n` trials.
#[must_use]
pub fn wilson_ci95(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    const Z: f64 = 1.959_963_984_540_054;
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z * Z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// The summary of `metrics`, one per person; `None` when empty.
#[must_use]
pub fn summarize(metrics: &[Metrics]) -> Option<PopulationSummary> {
    let detached: Vec<bool> = metrics.iter().map(|m| m.detached).collect();
    let energy: Vec<f64> = metrics.iter().map(|m| m.energy_j).collect();
    let peak: Vec<f64> = metrics.iter().map(|m| m.effort.peak_force_n).collect();
    summarize_columns(&detached, &energy, &peak)
}

/// [`summarize`] from the table's `detached`, `energy_j` and
/// `effort.peak_force_n` columns (people in order; a table put together
/// from chunks gets the very summary of the whole); `None` when empty or
/// of unequal lengths.
#[must_use]
pub fn summarize_columns(
    detached: &[bool],
    energy_j: &[f64],
    peak_force_n: &[f64],
) -> Option<PopulationSummary> {
    let n = detached.len();
    if energy_j.len() != n || peak_force_n.len() != n {
        return None;
    }
    let k = detached.iter().filter(|d| **d).count();
    Some(PopulationSummary {
        n,
        detached: k,
        detachment_rate: k as f64 / n as f64,
        detachment_ci95: wilson_ci95(k, n),
        energy_j: Spread::of(energy_j)?,
        peak_force_n: Spread::of(peak_force_n)?,
    })
}
