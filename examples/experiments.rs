//! Reruns the paper's two experiments in the simulator and draws the
//! figures of docs/experiments.md into docs/img/ (PNG, 1000×600), then
//! prints the tables of that page as Markdown on stdout.
//!
//! `cargo run --release --example experiments` (from the repository root).

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use tandem_core::admittance::{Controller, ControllerInput, TickOutput};
use tandem_core::params::{DampingMode, Params};
use tandem_core::sim::passivity::PassivityAudit;
use tandem_core::sim::robot::RobotState;
use tandem_core::sim::{Metrics, PersonMode, Scenario, ScenarioKind, SimWorld, run_scenario};

/// A subset of DejaVu Sans (Bitstream Vera licence, examples/fonts/).
const FONT: &[u8] = include_bytes!("fonts/DejaVuSans-subset.ttf");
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

/// Half way to white: the BAP-off line of a pair.
fn lighten(c: RGBColor) -> RGBColor {
    let half = |x: u8| x / 2 + 128;
    RGBColor(half(c.0), half(c.1), half(c.2))
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// A line of the figure: label, colour, points.
type Series = (String, RGBColor, Vec<(f64, f64)>);

/// Draws `series` (and `dashed` horizontal lines at a level) into `area`
/// under `title`, with a one-line legend between the title and the plot.
fn panel(
    area: &Area<'_>,
    title: &str,
    y_desc: &str,
    x_range: (f64, f64),
    y_range: (f64, f64),
    series: &[Series],
    dashed: &[(String, RGBColor, f64)],
) -> anyhow::Result<()> {
    let body = area.titled(title, ("sans-serif", 20))?;
    let (strip, plot) = body.split_vertically(26);
    let font: TextStyle = ("sans-serif", 15).into();
    let mut x = 70;
    let entries = series
        .iter()
        .map(|(l, c, _)| (l, *c, false))
        .chain(dashed.iter().map(|(l, c, _)| (l, *c, true)));
    for (label, color, is_dashed) in entries {
        let style = color.stroke_width(3);
        if is_dashed {
            for k in 0..3 {
                let x0 = x + 9 * k;
                strip.draw(&PathElement::new(vec![(x0, 12), (x0 + 5, 12)], style))?;
            }
        } else {
            strip.draw(&PathElement::new(vec![(x, 12), (x + 24, 12)], style))?;
        }
        strip.draw(&Text::new(label.clone(), (x + 30, 3), font.clone()))?;
        let (w, _) = strip.estimate_text_size(label, &font)?;
        x += 30 + i32::try_from(w).unwrap_or(100) + 22;
    }
    let mut chart = ChartBuilder::on(&plot)
        .margin(12)
        .margin_top(4)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (_, color, pts) in series {
        chart.draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?;
    }
    for (_, color, y) in dashed {
        let line = [(x_range.0, *y), (x_range.1, *y)];
        chart.draw_series(DashedLineSeries::new(line, 8, 5, color.stroke_width(2)))?;
    }
    Ok(())
}

const BLUE_: RGBColor = RGBColor(31, 119, 180);
const ORANGE_: RGBColor = RGBColor(255, 127, 14);
const GREEN_: RGBColor = RGBColor(44, 160, 44);
const RED_: RGBColor = RGBColor(214, 39, 40);
const PURPLE_: RGBColor = RGBColor(148, 103, 189);
const GREY_: RGBColor = RGBColor(90, 90, 90);

/// Figure 1: v_x and E(t) for ζ low, high and variable (paper Fig. 8).
fn translation(out: &mut String) -> anyhow::Result<()> {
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
fn arc(out: &mut String) -> anyhow::Result<()> {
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

/// The sensor-rate × walking-speed study of the arc (BAP on and off).
fn study(out: &mut String) -> anyhow::Result<()> {
    let move_times = [1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0];
    let rates = [10.0, 50.0, 500.0];
    let mut lines: Vec<Series> = Vec::new();
    out.push_str("| arc time (s) | peak hand speed (m/s) |");
    for hz in rates {
        out.push_str(&format!(" {hz} Hz off | {hz} Hz on |"));
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|---|".repeat(rates.len()));
    out.push('\n');
    let mut cells = vec![Vec::new(); move_times.len()];
    for (r, hz) in rates.into_iter().enumerate() {
        for on in [false, true] {
            let mut pts = Vec::new();
            for (k, mt) in move_times.into_iter().enumerate() {
                let scenario = Scenario {
                    move_time_s: mt,
                    sensor_hz: hz,
                    ..Scenario::new(ScenarioKind::Arc)
                };
                let m = run_scenario(&scenario, bap(on), |_, _| {})?;
                pts.push((90.0 / mt, m.min_chamber_force_n.max(-60.0)));
                cells[k].push(match m.detached_at_s {
                    Some(t) => format!("**drop {:.2} s**", t - scenario.start_delay_s),
                    None => format!("held ({:.0} N)", m.min_chamber_force_n),
                });
            }
            let base = [RED_, ORANGE_, BLUE_][r];
            let color = if on { base } else { lighten(base) };
            lines.push((
                format!("{hz} Hz, BAP {}", if on { "on" } else { "off" }),
                color,
                pts,
            ));
        }
    }
    let r = Scenario::new(ScenarioKind::Arc).end_radius_m();
    for (k, mt) in move_times.into_iter().enumerate() {
        let speed = 1.875 * std::f64::consts::FRAC_PI_2 * r / mt;
        out.push_str(&format!(
            "| {mt} | {speed:.2} | {} |\n",
            cells[k].join(" | ")
        ));
    }
    let path = Path::new(IMG_DIR).join("bap_study.png");
    let root = BitMapBackend::new(&path, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Arc: lowest chamber force vs how fast the person walks it",
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(10.0f64..95.0, -52.0f64..-20.0)?;
    chart
        .configure_mesh()
        .x_desc("mean angular speed of the 90° arc (°/s)")
        .y_desc("min f_i while held (N)")
        .label_style(("sans-serif", 14))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (i, (label, color, pts)) in lines.iter().enumerate() {
        let color = *color;
        let style = if i % 2 == 1 {
            color.stroke_width(3)
        } else {
            color.stroke_width(1)
        };
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), style))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, color.filled())))?;
    }
    chart.draw_series(DashedLineSeries::new(
        [(10.0, -48.0), (95.0, -48.0)],
        8,
        5,
        GREY_.stroke_width(2),
    ))?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The fastest arc (shortest arc time on a grid) that BAP still holds,
/// with every slower one, per sensor rate and robot lag.
fn fastest_held(out: &mut String) -> anyhow::Result<()> {
    let move_times = [1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 4.0];
    let lags = [0.0, 0.05, 0.1, 0.2];
    out.push_str("| sensor | BAP |");
    for lag in lags {
        out.push_str(&format!(" lag {lag} s |"));
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|".repeat(lags.len()));
    out.push('\n');
    for hz in [10.0, 50.0, 500.0] {
        for on in [false, true] {
            out.push_str(&format!("| {hz} Hz | {} |", if on { "on" } else { "off" }));
            for lag in lags {
                let mut fastest = None;
                for mt in move_times.iter().rev() {
                    let scenario = Scenario {
                        move_time_s: *mt,
                        sensor_hz: hz,
                        robot_lag_s: lag,
                        ..Scenario::new(ScenarioKind::Arc)
                    };
                    if run_scenario(&scenario, bap(on), |_, _| {})?.detached {
                        break;
                    }
                    fastest = Some(*mt);
                }
                let cell = fastest.map_or_else(|| "> 4 s".to_owned(), |mt| format!("{mt} s"));
                out.push_str(&format!(" {cell} |"));
            }
            out.push('\n');
        }
    }
    Ok(())
}

/// "holds" for a margin ≥ 0 up to rounding, else the margin.
fn verdict(margin_j: f64) -> String {
    if margin_j >= -1e-9 {
        "holds".to_owned()
    } else {
        format!("broken by {:.1e} J", -margin_j)
    }
}

/// The passivity audit along the figures' runs, and the still-hand case
/// at three sensor rates.
fn passivity(out: &mut String) -> anyhow::Result<()> {
    out.push_str("| run | ΔK ≤ ∫v·u dt and ≤ ¼uᵀ(ζD)⁻¹u dt, every step | L(t) − L(0) ≤ ∫v·u_h dt: worst margin (J) | at t (s) | max W (J) |\n");
    out.push_str("|---|---|---|---|---|\n");
    let runs = [
        (
            "translate, ζ variable",
            Scenario::new(ScenarioKind::Translate),
            translation_params(DampingMode::Variable),
        ),
        (
            "arc 10 Hz, BAP on",
            Scenario::new(ScenarioKind::Arc),
            bap(true),
        ),
        (
            "arc 10 Hz, BAP off",
            Scenario::new(ScenarioKind::Arc),
            bap(false),
        ),
        (
            "arc 500 Hz, BAP on",
            Scenario {
                sensor_hz: 500.0,
                ..Scenario::new(ScenarioKind::Arc)
            },
            bap(true),
        ),
    ];
    for (name, scenario, params) in runs {
        let mut audit = PassivityAudit::new(params);
        let mut w_max: f64 = 0.0;
        run_scenario(&scenario, params, |row, _| {
            audit.push(row.time_s, &row.tick);
            w_max = w_max.max(row.tick.w);
        })?;
        out.push_str(&format!(
            "| {name} | {} | {:.3} | {:.2} | {:.1} |\n",
            verdict(
                audit
                    .min_step_supply_margin_j
                    .min(audit.min_step_bound_margin_j)
            ),
            audit.min_storage_margin_j,
            audit.worst_storage_time_s,
            w_max
        ));
    }
    for hz in [500.0, 50.0, 10.0] {
        let scenario = Scenario {
            sensor_hz: hz,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let mut world = SimWorld::new(scenario, PersonMode::Scripted)?;
        world.set_robot(RobotState {
            pose_world: [0.0, 0.0, -0.2],
            velocity_body: [0.0; 3],
        });
        let params = bap(true);
        let mut controller = Controller::new(params)?;
        let mut audit = PassivityAudit::new(params);
        let mut sample = world.observe();
        let mut w_max: f64 = 0.0;
        for k in 0..1500u32 {
            let tick = controller.step(&ControllerInput {
                u_h: sample.u_h,
                f: sample.f_n,
                dt_s: DT,
            });
            audit.push(f64::from(k) * DT, &tick);
            w_max = w_max.max(tick.w);
            sample = world.step(tick.v, DT);
        }
        out.push_str(&format!(
            "| still hand, robot 0.2 rad off, {hz} Hz, BAP on | {} | {:.3} | {:.2} | {:.1} |\n",
            verdict(
                audit
                    .min_step_supply_margin_j
                    .min(audit.min_step_bound_margin_j)
            ),
            audit.min_storage_margin_j,
            audit.worst_storage_time_s,
            w_max
        ));
    }
    Ok(())
}

/// 1000 runs of the 12 s arc on one core.
fn batch(out: &mut String) -> anyhow::Result<()> {
    let scenario = Scenario::new(ScenarioKind::Arc);
    let start = Instant::now();
    let mut held = 0;
    for k in 0..1000u32 {
        let s = Scenario {
            move_time_s: 1.0 + 0.005 * f64::from(k),
            ..scenario
        };
        let m = run_scenario(&s, bap(k % 2 == 0), |_, _| {})?;
        held += u32::from(!m.detached);
    }
    let secs = start.elapsed().as_secs_f64();
    out.push_str(&format!(
        "1000 arc runs of 12 s (6000 ticks each, BAP alternating, arc time 1–6 s): {secs:.2} s on one core, {:.1} M ticks/s; {held} held.\n",
        6.0 / secs
    ));
    Ok(())
}

fn main() -> anyhow::Result<()> {
    register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| anyhow::anyhow!("the shipped font does not parse"))?;
    std::fs::create_dir_all(IMG_DIR).with_context(|| format!("creating {IMG_DIR}"))?;
    let mut out = String::new();
    out.push_str("## Translation\n\n");
    translation(&mut out).context("translation figure")?;
    out.push_str("\n## Arc\n\n");
    arc(&mut out).context("arc figure")?;
    out.push_str("\n## Sensor rate × walking speed\n\n");
    study(&mut out).context("study")?;
    out.push_str("\nShortest arc time held (every slower arc held too):\n\n");
    fastest_held(&mut out).context("fastest arc")?;
    out.push_str("\n## Passivity\n\n");
    passivity(&mut out).context("passivity")?;
    out.push_str("\n## Batch\n\n");
    batch(&mut out).context("batch")?;
    print!("{out}");
    Ok(())
}
