//! The live plots (paper Fig. 7 and 9): chamber forces with f_min, f_m with
//! f0 and 0, the BAP torque with −∂W/∂f_m, ζ, P⁺, energy and velocities.
//!
//! All plots share one time axis. Each frame the history is decimated once
//! for that axis ([`crate::model::ColumnReducer`]) and the plots borrow the
//! result, so the cost of a frame follows the plot width, not the history.
//! Live, the axis follows the newest tick; dragging or scrolling a plot (or
//! Pause) freezes it for pan and zoom (Ctrl + scroll); double-click or Live
//! goes back.

use egui::{Color32, Ui};
use egui_plot::{GridInput, GridMark, HLine, Line, Plot, PlotPoints};

use crate::model::{Signal, View};
use crate::state::Dashboard;

/// One plot: a title and the signals it draws.
struct Spec {
    id: &'static str,
    title: &'static str,
    signals: &'static [Signal],
}

const PLOTS: [Spec; 7] = [
    Spec {
        id: "plot_forces",
        title: "Forces (N)",
        signals: &[Signal::F1, Signal::F2, Signal::F3, Signal::F4],
    },
    Spec {
        id: "plot_fm",
        title: "Barrier margin f_m (N)",
        signals: &[Signal::FM],
    },
    Spec {
        id: "plot_bap",
        title: "BAP torque (N·m)",
        signals: &[Signal::FV, Signal::NegDwDfm],
    },
    Spec {
        id: "plot_zeta",
        title: "Damping factor ζ",
        signals: &[Signal::Zeta],
    },
    Spec {
        id: "plot_power",
        title: "Positive power P+ (W)",
        signals: &[Signal::PowerPos],
    },
    Spec {
        id: "plot_energy",
        title: "Energy E (J)",
        signals: &[Signal::Energy],
    },
    Spec {
        id: "plot_velocity",
        title: "Velocity (m/s, rad/s)",
        signals: &[Signal::Vx, Signal::Vy, Signal::Omega],
    },
];

/// Line colour of a signal.
fn colour(signal: Signal) -> Color32 {
    match signal {
        Signal::F1 | Signal::FM | Signal::Zeta | Signal::Vx => Color32::from_rgb(66, 133, 244),
        Signal::F2 | Signal::NegDwDfm | Signal::Vy => Color32::from_rgb(234, 67, 53),
        Signal::F3 | Signal::Omega => Color32::from_rgb(52, 168, 83),
        Signal::F4 => Color32::from_rgb(251, 188, 5),
        Signal::FV | Signal::PowerPos | Signal::Energy => Color32::from_rgb(171, 71, 188),
    }
}

/// Draws every plot in a two-column grid filling the space given.
pub fn plots_ui(ui: &mut Ui, s: &mut Dashboard) {
    let (start_s, end_s) = s.plot_range();
    let gap = ui.spacing().item_spacing;
    let column_w = ((ui.available_width() - gap.x) / 2.0).max(50.0);
    let columns = (column_w * ui.ctx().pixels_per_point()).round() as usize;
    s.window.columns = columns.max(1);
    s.reducer.prepare(
        &s.history,
        View {
            start_s,
            end_s,
            columns: s.window.columns,
        },
    );
    let rows = PLOTS.len().div_ceil(2);
    let plot_h = ((ui.available_height() - rows as f32 * (gap.y + 18.0)) / rows as f32).max(60.0);
    let mut interaction: Option<(f64, f64)> = None;
    let mut back_to_live = false;
    ui.columns(2, |cols| {
        for (i, spec) in PLOTS.iter().enumerate() {
            let ui = &mut cols[i % 2];
            let outcome = plot_ui(ui, s, spec, plot_h, (start_s, end_s));
            interaction = outcome.moved.or(interaction);
            back_to_live |= outcome.reset;
        }
    });
    if back_to_live {
        s.window.live = true;
    } else if let Some(range) = interaction {
        s.window.live = false;
        s.window.frozen = range;
    }
}

struct Outcome {
    /// The user panned or zoomed: the new x range.
    moved: Option<(f64, f64)>,
    /// The user double-clicked: back to live.
    reset: bool,
}

fn plot_ui(ui: &mut Ui, s: &mut Dashboard, spec: &Spec, height: f32, range: (f64, f64)) -> Outcome {
    header_ui(ui, s, spec);
    let live = s.window.live;
    let f_min = s.params.f_min;
    let f0 = s.params.f0;
    let reducer = &s.reducer;
    let plot = Plot::new(spec.id)
        .height(height)
        .link_axis(egui::Id::unique("tandem_time"), [true, false])
        .link_cursor(egui::Id::unique("tandem_time"), [true, false])
        .allow_zoom([true, false])
        .allow_drag([true, false])
        .allow_scroll([true, false])
        .allow_boxed_zoom(false)
        .allow_double_click_reset(false)
        .y_axis_min_width(36.0)
        .x_grid_spacer(time_marks);
    let response = plot.show(ui, |plot_ui| {
        if live {
            plot_ui.set_plot_bounds_x(range.0..=range.1);
        }
        plot_ui.set_auto_bounds([false, true]);
        for &signal in spec.signals {
            let points = PlotPoints::Borrowed(reducer.points(signal.index()));
            plot_ui.line(
                Line::new(signal.label(), points)
                    .color(colour(signal))
                    .width(1.2),
            );
        }
        match spec.id {
            "plot_forces" => plot_ui.hline(
                HLine::new("f_min", f_min)
                    .color(Color32::from_rgb(230, 80, 60))
                    .style(egui_plot::LineStyle::dashed_loose()),
            ),
            "plot_fm" => {
                plot_ui.hline(
                    HLine::new("f0", f0)
                        .color(Color32::GRAY)
                        .style(egui_plot::LineStyle::dashed_loose()),
                );
                plot_ui.hline(HLine::new("0", 0.0).color(Color32::from_rgb(230, 80, 60)));
            }
            _ => {}
        }
    });
    s.probe.rect(spec.id, response.response.rect);
    let r = &response.response;
    let reset = r.double_clicked();
    let scrolled = r.hovered() && ui.input(|i| i.smooth_scroll_delta != egui::Vec2::ZERO);
    let bounds = response.transform.bounds();
    let moved = (r.dragged() || scrolled).then(|| (bounds.min()[0], bounds.max()[0]));
    Outcome { moved, reset }
}

/// Title, the signals in their colours with their newest values (the
/// legend; also what a test can read), and the reference lines.
fn header_ui(ui: &mut Ui, s: &Dashboard, spec: &Spec) {
    ui.horizontal(|ui| {
        ui.strong(spec.title);
        for &signal in spec.signals {
            let text = match &s.latest {
                Some(r) => format!("{} {:.2}", signal.label(), signal.of(r)),
                None => signal.label().to_owned(),
            };
            ui.label(egui::RichText::new(text).color(colour(signal)).small());
        }
        let reference = match spec.id {
            "plot_forces" => "- - f_min".to_owned(),
            "plot_fm" => "- - f0".to_owned(),
            _ => String::new(),
        };
        if !reference.is_empty() {
            ui.label(egui::RichText::new(reference).weak().small());
        }
    });
}

/// Time-axis marks at 1, 2 or 5 × 10^k seconds, about five labels across,
/// with minor marks at a fifth of that (egui_plot's default spacer steps by
/// powers of ten, which leaves a 10 s window with one label).
#[allow(clippy::needless_pass_by_value)] // the signature egui_plot wants
fn time_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return Vec::new();
    }
    let rough = span / 5.0;
    let decade = 10f64.powf(rough.log10().floor());
    let major = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|step| *step >= rough)
        .unwrap_or(10.0 * decade);
    let minor = major / 5.0;
    let mut marks = Vec::new();
    let (first, last) = ((lo / minor).ceil() as i64, (hi / minor).floor() as i64);
    for k in first..=last.min(first + 1000) {
        let value = k as f64 * minor;
        let step_size = if k % 5 == 0 { major } else { minor };
        marks.push(GridMark { value, step_size });
    }
    marks
}
