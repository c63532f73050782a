//! The figures' drawing helpers: the pair colours and one titled panel
//! with its legend strip.

use plotters::prelude::*;

/// Half way to white: the BAP-off line of a pair.
pub fn lighten(c: RGBColor) -> RGBColor {
    let half = |x: u8| x / 2 + 128;
    RGBColor(half(c.0), half(c.1), half(c.2))
}

pub type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// A line of the figure: label, colour, points.
pub type Series = (String, RGBColor, Vec<(f64, f64)>);

/// Draws `series` (and `dashed` horizontal lines at a level) into `area`
/// under `title`, with a one-line legend between the title and the plot.
pub fn panel(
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

pub const BLUE_: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE_: RGBColor = RGBColor(255, 127, 14);
pub const GREEN_: RGBColor = RGBColor(44, 160, 44);
pub const RED_: RGBColor = RGBColor(214, 39, 40);
pub const PURPLE_: RGBColor = RGBColor(148, 103, 189);
pub const GREY_: RGBColor = RGBColor(90, 90, 90);
