//! The row above each plot: its title, the legend (each series in its
//! colour with its value at the cursor, or the newest value, a click hides
//! or shows it), the fixed-range menu and the reference lines. And the
//! toolbar above all the plots: extra signals, export, the cursor time.

use egui::{Color32, RichText, Sense, Ui};

use super::readout::Readout;
use crate::model::Signal;
use crate::model::plot_prefs::{FixedRange, PlotId};
use crate::state::Dashboard;

/// Line colour of a signal.
#[must_use]
pub fn colour(signal: Signal) -> Color32 {
    const BLUE: Color32 = Color32::from_rgb(66, 133, 244);
    const RED: Color32 = Color32::from_rgb(234, 67, 53);
    const GREEN: Color32 = Color32::from_rgb(52, 168, 83);
    const YELLOW: Color32 = Color32::from_rgb(251, 188, 5);
    const PURPLE: Color32 = Color32::from_rgb(171, 71, 188);
    match signal {
        Signal::F1 | Signal::FM | Signal::Zeta | Signal::Vx => BLUE,
        Signal::HandFx | Signal::PoseX | Signal::DwDfm => BLUE,
        Signal::F2 | Signal::NegDwDfm | Signal::Vy | Signal::HandFy | Signal::PoseY => RED,
        Signal::F3 | Signal::Omega | Signal::PoseTheta => GREEN,
        Signal::F4 => YELLOW,
        Signal::FV | Signal::PowerPos | Signal::Energy | Signal::HandTau | Signal::W => PURPLE,
    }
}

/// The header of plot `id`, one row of the height given.
pub fn header_ui(ui: &mut Ui, s: &mut Dashboard, id: PlotId, readout: &Readout, height: f32) {
    // A child in a rect of its own: a long legend (four forces with B's
    // values) is cut at the column instead of widening it.
    let size = egui::vec2(ui.available_width(), height);
    let (rect, _) = ui.allocate_exact_size(size, Sense::hover());
    let layout = egui::Layout::left_to_right(egui::Align::Center);
    let mut child = ui.new_child(egui::UiBuilder::new().max_rect(rect).layout(layout));
    child.set_clip_rect(rect.intersect(ui.clip_rect()));
    let ui = &mut child;
    ui.strong(id.title());
    // First, so a long legend cut at the column never hides it.
    fixed_range_ui(ui, s, id);
    for &signal in id.signals() {
        let hidden = s.plots.hidden.contains(&signal);
        let mut text = RichText::new(readout.text(signal)).small();
        text = if hidden {
            text.strikethrough().weak()
        } else {
            text.color(colour(signal))
        };
        let r = ui
            .add(egui::Label::new(text).sense(Sense::click()))
            .on_hover_text(if hidden {
                "Click to show"
            } else {
                "Click to hide"
            });
        if r.clicked() {
            s.plots.toggle_hidden(signal);
        }
    }
    let reference = match id {
        PlotId::Forces => "- - f_min",
        PlotId::Margin => "- - f0",
        _ => "",
    };
    if !reference.is_empty() {
        ui.label(RichText::new(reference).weak().small());
    }
}

/// A small menu to fix plot `id`'s y range (default: what it shows now).
fn fixed_range_ui(ui: &mut Ui, s: &mut Dashboard, id: PlotId) {
    let on = s.plots.fixed_range(id).is_some();
    let label = RichText::new(if on { "y fixed" } else { "y" }).small();
    ui.menu_button(label, |ui| {
        let range = s.plots.fixed.entry(id).or_insert(FixedRange {
            on: false,
            min: -1.0,
            max: 1.0,
        });
        ui.checkbox(&mut range.on, "Fixed y range");
        let speed = ((range.max - range.min).abs() / 100.0).max(1e-3);
        ui.horizontal(|ui| {
            let l = ui.label("min");
            ui.add(egui::DragValue::new(&mut range.min).speed(speed))
                .labelled_by(l.id);
            let l = ui.label("max");
            ui.add(egui::DragValue::new(&mut range.max).speed(speed))
                .labelled_by(l.id);
        });
        if range.on && range.max <= range.min {
            ui.colored_label(Color32::from_rgb(230, 80, 60), "max must be above min");
        }
    });
}

/// The row above the plots: the extra-signals menu, "Export view", the
/// cursor time and what the last export did. One row of fixed height, so
/// a message never moves the plots.
pub fn toolbar_ui(ui: &mut Ui, s: &mut Dashboard, readout: &Readout) -> bool {
    let mut export = false;
    ui.horizontal(|ui| {
        ui.menu_button("Signals…", |ui| {
            for id in PlotId::ALL.into_iter().filter(|p| !p.is_default()) {
                let mut on = s.plots.extra.contains(&id);
                if ui.checkbox(&mut on, id.title()).changed() {
                    if on {
                        s.plots.extra.insert(id);
                    } else {
                        s.plots.extra.remove(&id);
                    }
                }
            }
        });
        // No tooltip: it would be in the screenshot.
        export = ui.button("Export view").clicked();
        let t = readout.time.map_or_else(
            || "cursor: newest values".to_owned(),
            |t| format!("cursor t = {t:.3} s"),
        );
        ui.label(RichText::new(t).small().monospace());
        if let Some(msg) = &s.plots.export_message {
            ui.label(RichText::new(msg).small().weak());
        }
    });
    export
}
