//! The review bar, above the plots while a recorded trial is
//! shown: its name, "Back to live", play/pause, the speed, a scrub slider
//! over the whole trial and the playhead time; with a trial B overlaid,
//! its name, where the two are aligned (their starts or an event of A and
//! the same kind of event of B) and "Clear B".
//!
//! Space stays the E-STOP key here: nothing in this bar takes it.

use egui::{Color32, RichText, Ui};

use crate::model::review::{Align, Review, SPEEDS};
use crate::model::review_play::kind_name;
use crate::state::Dashboard;

const NOTE: Color32 = Color32::from_rgb(230, 160, 60);

/// Publishes `view` (`live` or `review`) and `trial` (the open trial's
/// name, empty when live) on the probe.
pub fn publish_view(s: &mut Dashboard) {
    let (view, trial) = match &s.review {
        Some(r) => ("review", r.a.name.clone()),
        None => ("live", String::new()),
    };
    s.probe.value("view", view);
    s.probe.value("trial", trial);
}

/// Moves the playhead by the time since the last frame and draws the bar.
pub fn review_ui(ui: &mut Ui, s: &mut Dashboard) {
    let now = s.now_s;
    let Some(r) = s.review.as_mut() else {
        return;
    };
    r.advance(now);
    if r.playing {
        ui.ctx().request_repaint();
    }
    let mut leave = false;
    // Wrapped: a narrow centre keeps every control on screen.
    ui.horizontal_wrapped(|ui| {
        ui.label(RichText::new(format!("Reviewing {}", r.a.name)).strong());
        leave = ui.button("Back to live").clicked();
        ui.separator();
        play_ui(ui, r);
    });
    let (start, end) = (r.a.start_s(), r.a.end_s().max(r.a.start_s()));
    let mut t = r.playhead_s;
    let slider = ui
        .scope(|ui| {
            ui.spacing_mut().slider_width = (ui.available_width() - 120.0).max(100.0);
            ui.add(
                egui::Slider::new(&mut t, start..=end)
                    .text("t (s)")
                    .fixed_decimals(3),
            )
        })
        .inner;
    s.probe.rect("review_scrub", slider.rect);
    if slider.changed() {
        r.scrub(t);
    }
    if r.b.is_some() {
        ui.horizontal_wrapped(|ui| b_ui(ui, r));
    }
    if leave {
        s.back_to_live();
    }
}

fn play_ui(ui: &mut Ui, r: &mut Review) {
    let label = if r.playing { "Pause" } else { "Play" };
    if ui.button(label).clicked() {
        r.set_playing(!r.playing);
    }
    for speed in SPEEDS {
        if ui
            .selectable_label((r.speed - speed).abs() < 1e-9, format!("{speed}×"))
            .clicked()
        {
            r.speed = speed;
        }
    }
    ui.separator();
    ui.monospace(format!("{:.3} / {:.3} s", r.playhead_s, r.a.end_s()));
}

fn b_ui(ui: &mut Ui, r: &mut Review) {
    let Some(b) = &r.b else {
        return;
    };
    ui.label(format!("B: {}", b.name));
    ui.label(format!("offset {:+.3} s", r.b_offset_s));
    let shown = match r.align {
        Align::Start => "start".to_owned(),
        Align::Event(i) => r.a.markers.get(i).map_or_else(String::new, event_text),
    };
    let mut chosen = None;
    egui::ComboBox::from_label("aligned at")
        .selected_text(shown)
        .width(220.0)
        .show_ui(ui, |ui| {
            if ui
                .selectable_label(r.align == Align::Start, "start")
                .clicked()
            {
                chosen = Some(Align::Start);
            }
            for (i, m) in r.a.markers.iter().enumerate() {
                if ui
                    .selectable_label(r.align == Align::Event(i), event_text(m))
                    .clicked()
                {
                    chosen = Some(Align::Event(i));
                }
            }
        });
    if let Some(align) = chosen {
        // A failure keeps the offset; the note says why.
        let _ = r.realign(align);
    }
    if ui.button("Clear B").clicked() {
        r.clear_b();
        return;
    }
    if let Some(note) = &r.note {
        ui.label(RichText::new(note).color(NOTE));
    }
}

/// An event of A as the alignment menu lists it.
fn event_text(m: &crate::model::review::Marker) -> String {
    format!("{:.3} s {}: {}", m.t, kind_name(m.kind), m.label)
}
