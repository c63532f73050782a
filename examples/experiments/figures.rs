//! Figures 1 and 2 of docs/experiments.md: the translation (paper Fig. 8)
//! and the arc (paper Figs. 7, 9).

use std::path::Path;

use plotters::prelude::*;
use tandem_core::params::DampingMode;
use tandem_core::sim::{Scenario, ScenarioKind};

use crate::plot::*;
use crate::*;

/// Figure 1: v_x and E(t) for ζ low, high and variable (paper Fig. 8).
pub fn translation(out: &mut String) -> anyhow::Result<()> {
    let scenario = Scenario::new(ScenarioKind::Translate);
    let modes = [
        ("ζ low (0.4)", DampingMode::Low, RED_),
        ("ζ high (1.5)", DampingMode::High, GREEN_),
        ("ζ variable", DampingMode::Variable, BLUE_),
    ];
    let mut velocity: Vec<Series> = Vec::new();
    let mut energy: Vec<Series> = Vec::new();
    let mut metrics = Vec::new();
    for (label, mode, color) in modes {
        let (points, m) = record(&scenario, translation_params(mode))?;
        velocity.push((
            label.to_owned(),
            color,
            points.iter().map(|p| (p.t, p.tick.v[0])).collect(),
        ));
        energy.push((
            label.to_owned(),
            color,
            points.iter().map(|p| (p.t, p.tick.energy_j)).collect(),
        ));
        metrics.push((label, m));
    }
    let path = Path::new(IMG_DIR).join("translation.png");
    let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, right) = root.split_horizontally(SIZE.0 / 2);
    let e_max = metrics.iter().map(|(_, m)| m.energy_j).fold(0.0, f64::max);
    panel(
        &left,
        "(a) commanded velocity v_x",
        "v_x (m/s)",
        (0.0, scenario.duration_s),
        (-0.3, 0.9),
        &velocity,
        &[],
    )?;
    panel(
        &right,
        "(b) cumulative energy E",
        "E (J)",
        (0.0, scenario.duration_s),
        (0.0, 1.15 * e_max),
        &energy,
        &[],
    )?;
    root.present()?;
    let var = metrics[2].1.energy_j;
    out.push_str("| ζ | energy E (J) | E / E_variable | settle time (s) | overshoot (cm) | peak speed (m/s) |\n");
    out.push_str("|---|---|---|---|---|---|\n");
    for (label, m) in &metrics {
        out.push_str(&format!(
            "| {label} | {:.2} | {:.2} | {} | {:.1} | {:.2} |\n",
            m.energy_j,
            m.energy_j / var,
            opt(m.settle_time_s),
            100.0 * m.overshoot_m,
            m.peak_speed
        ));
    }
    Ok(())
}

/// Figure 2: f_1..f_4 with f_min, f_m and the BAP torque, BAP off and on
/// (paper Fig. 6).
pub fn arc(out: &mut String) -> anyhow::Result<()> {
    let scenario = Scenario::new(ScenarioKind::Arc);
    let path = Path::new(IMG_DIR).join("arc.png");
    let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let columns = root.split_evenly((2, 2));
    out.push_str(
        "| BAP | detached at (s) | min f_i (N) | min f_m (N) | final θ (°) | peak |F_v| (N·m) |\n",
    );
    out.push_str("|---|---|---|---|---|---|\n");
    for (col, on) in [false, true].into_iter().enumerate() {
        let (points, m) = record(&scenario, bap(on))?;
        let name = if on { "BAP on" } else { "BAP off" };
        let colors = [BLUE_, ORANGE_, GREEN_, RED_];
        let mut forces: Vec<Series> = (0..4)
            .map(|i| {
                (
                    format!("f_{}", i + 1),
                    colors[i],
                    points.iter().map(|p| (p.t, p.tick.f[i])).collect(),
                )
            })
            .collect();
        forces.push((
            "f_m".to_owned(),
            PURPLE_,
            points.iter().map(|p| (p.t, p.tick.f_m)).collect(),
        ));
        let title = match m.detached_at_s {
            Some(t) => format!("{name}: f_i, f_m (detached at {t:.2} s)"),
            None => format!("{name}: f_i, f_m (held)"),
        };
        panel(
            &columns[col],
            &title,
            "force (N)",
            (2.0, 10.0),
            (-60.0, 60.0),
            &forces,
            &[("f_min".to_owned(), GREY_, Params::default().f_min)],
        )?;
        let torque = vec![(
            "F_v,z = −∂W/∂θ".to_owned(),
            BLUE_,
            points.iter().map(|p| (p.t, p.tick.f_v)).collect(),
        )];
        panel(
            &columns[col + 2],
            &format!("{name}: BAP torque"),
            "F_v,z (N·m)",
            (2.0, 10.0),
            (-5.0, 15.0),
            &torque,
            &[],
        )?;
        let peak = points.iter().map(|p| p.tick.f_v.abs()).fold(0.0, f64::max);
        out.push_str(&format!(
            "| {} | {} | {:.1} | {:.1} | {:.1} | {:.2} |\n",
            if on { "on" } else { "off" },
            opt(m.detached_at_s),
            m.min_chamber_force_n,
            m.min_f_m_n,
            m.final_pose[2].to_degrees(),
            peak
        ));
    }
    root.present()?;
    Ok(())
}
