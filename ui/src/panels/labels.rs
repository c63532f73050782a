//! The trial labels: subject, condition and notes of the next
//! trials, in a section closed by default. It shows the server's labels
//! (`GET /api/trial`); "Set labels" PUTs the boxes, checked with
//! tandem-core's rules first. The boxes are open for typing only while
//! the robot stands still: there Space types a space, everywhere else it
//! stays the E-STOP key.

use egui::{Color32, RichText, Ui};
use tandem_core::protocol::trial::TrialLabels;

use crate::api::Request;
use crate::state::Dashboard;

const ERROR: Color32 = Color32::from_rgb(230, 80, 60);

/// Draws the section.
pub fn labels_ui(ui: &mut Ui, s: &mut Dashboard) {
    let header = egui::CollapsingHeader::new("Trial labels")
        .id_salt("trial_labels")
        .default_open(false)
        .show(ui, |ui| form_ui(ui, s));
    s.probe.rect("trial_labels", header.header_response.rect);
    if header.body_returned.is_none() {
        s.labels.focused = false;
    }
}

fn form_ui(ui: &mut Ui, s: &mut Dashboard) {
    match &s.labels.server {
        Some(l) if *l == TrialLabels::default() => {
            ui.weak("the server's: none");
        }
        Some(l) => {
            let line = [&l.subject, &l.condition, &l.notes]
                .into_iter()
                .filter(|v| !v.is_empty())
                .map(String::as_str)
                .collect::<Vec<_>>()
                .join(" · ");
            ui.weak(format!("the server's: {line}"))
                .on_hover_text("the labels the next trial takes");
        }
        None => {
            ui.weak("(not read from the server yet)");
        }
    }
    let still = s.robot_still();
    let mut focused = false;
    let f = &mut s.labels;
    egui::Grid::new("labels_grid")
        .num_columns(2)
        .show(ui, |ui| {
            for (name, multiline) in [("subject", false), ("condition", false), ("notes", true)] {
                let label = ui.label(name);
                let text = match name {
                    "subject" => &mut f.edit.subject,
                    "condition" => &mut f.edit.condition,
                    _ => &mut f.edit.notes,
                };
                let edit = if multiline {
                    egui::TextEdit::multiline(text).desired_rows(2)
                } else {
                    egui::TextEdit::singleline(text)
                };
                let r = ui
                    .add_enabled(still, edit.desired_width(150.0).id_salt(name))
                    .labelled_by(label.id)
                    .on_disabled_hover_text(
                        "labels are set while the robot stands still (between trials)",
                    );
                focused |= r.has_focus();
                if r.changed() {
                    f.edited();
                }
                ui.end_row();
            }
        });
    f.focused = focused && still;
    let local = f.local_error();
    let pending = f.pending;
    ui.horizontal(|ui| {
        let r = ui.add_enabled(
            still && local.is_none() && !pending,
            egui::Button::new("Set labels"),
        );
        s.probe.rect("set_labels", r.rect);
        if r.clicked()
            && let Some(labels) = s.labels.commit()
        {
            s.outbox.push(Request::PutTrial(labels));
        }
        if s.labels.pending {
            ui.spinner();
        }
    });
    if let Some(msg) = local.as_ref().or(s.labels.server_error.as_ref()) {
        ui.label(RichText::new(msg).color(ERROR).small());
    }
}
