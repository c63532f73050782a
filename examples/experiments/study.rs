//! How fast the person may walk the arc before the object tears off, per
//! sensor rate, robot lag and BAP on/off.

use std::path::Path;

use plotters::prelude::*;
use tandem_core::sim::{Scenario, ScenarioKind, run_scenario};

use crate::plot::*;
use crate::*;

/// The sensor-rate × walking-speed study of the arc (BAP on and off).
pub fn study(out: &mut String) -> anyhow::Result<()> {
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
pub fn fastest_held(out: &mut String) -> anyhow::Result<()> {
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
