//! The plots (paper Fig. 7 and 9): chamber forces with f_min, f_m with
//! f0 and 0, the BAP torque with −∂W/∂f_m, ζ, P⁺, energy and velocities;
//! and on request the hand wrench, the controller pose, W and ∂W/∂f_m.
//!
//! All plots share one time axis. Each frame the history drawn
//! ([`Dashboard::plot_history`]) is decimated once for that axis
//! ([`crate::model::ColumnReducer`], only the series drawn) and the plots
//! borrow the result, so the cost of a frame follows the plot width, not
//! the history. Live, the axis follows the newest tick; dragging or
//! scrolling a plot (or Pause) freezes it for pan and zoom (Ctrl +
//! scroll); double-click or Live goes back. Each y axis fits its data
//! with a minimum span ([`PlotId::min_span`]) unless the reader fixed it.

mod axes;
mod export;
mod legend;
mod readout;
mod save;

use egui::{Color32, Ui};
use egui_plot::{HLine, Line, LineStyle, Plot, PlotPoint, PlotPoints, VLine};

use crate::model::plot_prefs::PlotId;
use crate::model::review::MarkerKind;
use crate::model::{ColumnReducer, Signal, View};
use crate::state::Dashboard;
use legend::colour;
use readout::Readout;

/// Room left under the plots so the bottom time labels clear the status
/// bar (points).
const BOTTOM_MARGIN: f32 = 6.0;

/// Draws the toolbar and every shown plot in a two-column grid filling the
/// space given.
pub fn plots_ui(ui: &mut Ui, s: &mut Dashboard) {
    export::poll(ui, s);
    s.probe.rect("plots_area", ui.max_rect());
    let readout = Readout::new(s);
    let export = legend::toolbar_ui(ui, s, &readout);
    let (start_s, end_s) = s.plot_range();
    let gap = ui.spacing().item_spacing;
    let column_w = ((ui.available_width() - gap.x) / 2.0).max(50.0);
    let columns = (column_w * ui.ctx().pixels_per_point()).round() as usize;
    s.window.columns = columns.max(1);
    prepare(s, start_s, end_s);
    // What the plots draw, for a browser test: the window and how many
    // samples the history drawn holds.
    s.probe
        .value("plot_window", format!("{start_s:.3}..{end_s:.3}"));
    s.probe
        .value("plot_samples", s.plot_history().span().len().to_string());
    let shown: Vec<PlotId> = s.plots.shown().collect();
    let header_h = ui.spacing().interact_size.y;
    let rows = shown.len().div_ceil(2) as f32;
    let free = ui.available_height() - BOTTOM_MARGIN - rows * (header_h + 2.0 * gap.y);
    let plot_h = (free / rows).max(60.0);
    let plots_top = ui.cursor().min;
    let mut interaction: Option<(f64, f64)> = None;
    let mut back_to_live = false;
    let mut cursor = None;
    // A window set from outside the plots (review, Pause) is applied once;
    // one the plots made themselves (pan, zoom) is theirs already.
    let follow = s.window.live
        || !s
            .plots
            .seen_x
            .is_some_and(|seen| same_x(seen, (start_s, end_s)));
    let mut seen = None;
    ui.columns(2, |cols| {
        for (i, &id) in shown.iter().enumerate() {
            let ui = &mut cols[i % 2];
            legend::header_ui(ui, s, id, &readout, header_h);
            let outcome = plot_ui(ui, s, id, plot_h, (start_s, end_s), follow);
            seen = Some(outcome.bounds);
            interaction = outcome.moved.or(interaction);
            back_to_live |= outcome.reset;
            cursor = outcome.cursor_t.or(cursor);
        }
    });
    let plots_rect = egui::Rect::from_min_max(plots_top, ui.min_rect().max);
    s.probe.rect("plots", plots_rect);
    s.plots.cursor_t = cursor;
    s.plots.seen_x = seen;
    s.probe.value(
        "readout_t",
        cursor.map_or_else(String::new, |t| format!("{t:.4}")),
    );
    if export {
        export::export_view(ui, s, plots_rect);
    }
    if back_to_live {
        s.window.live = true;
    } else if let Some(range) = interaction {
        s.window.live = false;
        s.window.frozen = range;
        s.plots.seen_x = Some(range);
    }
}

/// Two time windows equal up to rounding.
fn same_x(a: (f64, f64), b: (f64, f64)) -> bool {
    let tol = 1e-9 * (1.0 + (a.1 - a.0).abs());
    (a.0 - b.0).abs() <= tol && (a.1 - b.1).abs() <= tol
}

/// Decimates the drawn series of A (and of B, on its own time axis) for
/// this frame's window.
fn prepare(s: &mut Dashboard, start_s: f64, end_s: f64) {
    let columns = s.window.columns;
    let wanted: Vec<bool> = Signal::ALL.iter().map(|sig| s.plots.draws(*sig)).collect();
    let want = |i: usize| wanted.get(i).copied().unwrap_or(false);
    let mut reducer = std::mem::take(&mut s.reducer);
    let view = View {
        start_s,
        end_s,
        columns,
    };
    reducer.prepare_some(s.plot_history(), view, want);
    s.reducer = reducer;
    let mut overlay = std::mem::take(&mut s.plots.overlay_reducer);
    match s.plot_overlay() {
        Some((b, offset)) => {
            let view = View {
                start_s: start_s - offset,
                end_s: end_s - offset,
                columns,
            };
            overlay.prepare_some(b, view, want);
        }
        None => overlay = ColumnReducer::default(),
    }
    s.plots.overlay_reducer = overlay;
}

struct Outcome {
    /// The user panned or zoomed: the new x range.
    moved: Option<(f64, f64)>,
    /// The user double-clicked: back to live.
    reset: bool,
    /// The time under the pointer, when it is over this plot.
    cursor_t: Option<f64>,
    /// The x range the plot showed.
    bounds: (f64, f64),
}

/// The y range plot `id` shows: the fixed one, or its drawn data (A and B)
/// and reference lines with a margin and the plot's minimum span.
fn y_range(s: &Dashboard, id: PlotId, refs: &[f64]) -> (f64, f64) {
    if let Some(fixed) = s.plots.fixed_range(id) {
        return fixed;
    }
    let mut lo_hi: Option<(f64, f64)> = None;
    let offset = s.plot_overlay().map_or(0.0, |(_, o)| o);
    let (start, end) = s.plot_range();
    for &sig in id.signals().iter().filter(|sig| s.plots.draws(**sig)) {
        let a = s.reducer.points(sig.index()).iter();
        let b = s.plots.overlay_reducer.points(sig.index()).iter();
        let in_view = a
            .filter(|p| p.x >= start && p.x <= end)
            .chain(b.filter(|p| p.x + offset >= start && p.x + offset <= end));
        for p in in_view {
            lo_hi = Some(lo_hi.map_or((p.y, p.y), |(lo, hi)| (lo.min(p.y), hi.max(p.y))));
        }
    }
    axes::y_range(lo_hi, refs, id.min_span())
}

fn plot_ui(
    ui: &mut Ui,
    s: &mut Dashboard,
    id: PlotId,
    height: f32,
    range: (f64, f64),
    follow: bool,
) -> Outcome {
    let (f_min, f0) = (s.params.f_min, s.params.f0);
    let refs: &[f64] = match id {
        PlotId::Forces => &[f_min],
        PlotId::Margin => &[f0, 0.0],
        _ => &[],
    };
    let (y_lo, y_hi) = y_range(s, id, refs);
    let offset = s.plot_overlay().map_or(0.0, |(_, o)| o);
    let markers: Vec<(f64, MarkerKind)> = s.plot_markers().iter().map(|m| (m.t, m.kind)).collect();
    let playhead = s.playhead_s();
    let drawn: Vec<Signal> = id
        .signals()
        .iter()
        .copied()
        .filter(|sig| s.plots.draws(*sig))
        .collect();
    let reducer = &s.reducer;
    let overlay = &s.plots.overlay_reducer;
    let plot = Plot::new(id.id())
        .height(height)
        .link_axis(egui::Id::unique("tandem_time"), [true, false])
        .link_cursor(egui::Id::unique("tandem_time"), [true, false])
        .allow_zoom([true, false])
        .allow_drag([true, false])
        .allow_scroll([true, false])
        .allow_boxed_zoom(false)
        .allow_double_click_reset(false)
        .custom_x_axes(vec![axes::x_axis()])
        .custom_y_axes(vec![axes::y_axis()])
        .y_grid_spacer(axes::y_marks)
        .x_grid_spacer(axes::time_marks)
        // In software, one blended layer less over half the canvas.
        .show_background(!s.paint_lite);
    let response = plot.show(ui, |plot_ui| {
        if follow {
            plot_ui.set_plot_bounds_x(range.0..=range.1);
        }
        plot_ui.set_auto_bounds([false, false]);
        plot_ui.set_plot_bounds_y(y_lo..=y_hi);
        for &signal in &drawn {
            let b = overlay.points(signal.index());
            if !b.is_empty() {
                let shifted = b.iter().map(|p| PlotPoint::new(p.x + offset, p.y));
                plot_ui.line(
                    Line::new(
                        format!("{} (B)", signal.label()),
                        PlotPoints::Owned(shifted.collect()),
                    )
                    .color(colour(signal).gamma_multiply(0.5))
                    .style(LineStyle::dashed_dense())
                    .width(1.0),
                );
            }
            let points = PlotPoints::Borrowed(reducer.points(signal.index()));
            plot_ui.line(
                Line::new(signal.label(), points)
                    .color(colour(signal))
                    .width(1.2),
            );
        }
        reference_lines(plot_ui, id, f_min, f0);
        for &(t, kind) in &markers {
            plot_ui.vline(
                VLine::new("marker", t)
                    .color(marker_colour(kind))
                    .width(1.0),
            );
        }
        if let Some(t) = playhead {
            plot_ui.vline(VLine::new("playhead", t).color(Color32::WHITE).width(1.5));
        }
    });
    s.probe.rect(id.id(), response.response.rect);
    s.probe.rect(id.frame_id(), *response.transform.frame());
    s.probe.value("plot_markers", markers.len().to_string());
    let r = &response.response;
    let cursor_t = r
        .hover_pos()
        .filter(|p| response.transform.frame().contains(*p))
        .map(|p| response.transform.value_from_position(p).x);
    if let Some(pos) = r.hover_pos() {
        marker_tooltip(s, r, &response.transform, pos);
    }
    let reset = r.double_clicked();
    let scrolled = r.hovered() && ui.input(|i| i.smooth_scroll_delta != egui::Vec2::ZERO);
    let bounds = response.transform.bounds();
    let moved = (r.dragged() || scrolled).then(|| (bounds.min()[0], bounds.max()[0]));
    Outcome {
        moved,
        reset,
        cursor_t,
        bounds: (bounds.min()[0], bounds.max()[0]),
    }
}

/// f_min on the forces; f0 and the barrier (0) on f_m.
fn reference_lines(plot_ui: &mut egui_plot::PlotUi<'_>, id: PlotId, f_min: f64, f0: f64) {
    let red = Color32::from_rgb(230, 80, 60);
    match id {
        PlotId::Forces => {
            plot_ui.hline(
                HLine::new("f_min", f_min)
                    .color(red)
                    .style(LineStyle::dashed_loose()),
            );
        }
        PlotId::Margin => {
            let f0_line = HLine::new("f0", f0).color(Color32::GRAY);
            plot_ui.hline(f0_line.style(LineStyle::dashed_loose()));
            plot_ui.hline(HLine::new("0", 0.0).color(red));
        }
        _ => {}
    }
}

/// A marker's colour by what it marks.
fn marker_colour(kind: MarkerKind) -> Color32 {
    match kind {
        MarkerKind::Param => Color32::from_rgb(66, 133, 244),
        MarkerKind::Estop => Color32::from_rgb(230, 60, 60),
        MarkerKind::Detach => Color32::from_rgb(251, 140, 0),
        MarkerKind::Mode => Color32::from_rgb(52, 168, 83),
        MarkerKind::Other => Color32::GRAY,
    }
}

/// The label of the marker under the pointer (within 4 points), as a
/// tooltip.
fn marker_tooltip(
    s: &Dashboard,
    r: &egui::Response,
    transform: &egui_plot::PlotTransform,
    pos: egui::Pos2,
) {
    let near = s
        .plot_markers()
        .iter()
        .find(|m| (transform.position_from_point_x(m.t) - pos.x).abs() <= 4.0);
    if let Some(m) = near {
        r.clone()
            .on_hover_text_at_pointer(format!("{:.2} s: {}", m.t, m.label));
    }
}
