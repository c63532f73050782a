//! The bar that is always on screen: E-STOP first (also the Space key),
//! start / stop / reset, the BAP toggle, the damping mode, and the plot
//! window (live or paused).

use egui::{Color32, RichText, Ui};
use tandem_core::params::{DampingMode, ParamsPatch};

use crate::api::{ControlAction, Request};
use crate::state::Dashboard;

/// Draws the top bar.
pub fn top_bar_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.horizontal_wrapped(|ui| {
        estop_ui(ui, s);
        ui.separator();
        for (label, action) in [
            ("Start", ControlAction::Start),
            ("Stop", ControlAction::Stop),
        ] {
            let r = ui.button(label);
            s.probe.rect(action.as_str(), r.rect);
            if r.clicked() {
                s.control(action);
            }
        }
        let r = ui
            .button("Reset")
            .on_hover_text("Clear a stop, a detachment or an e-stop (asks first); never restarts");
        s.probe.rect("reset", r.rect);
        if r.clicked() {
            s.reset_pressed();
        }
        ui.separator();
        bap_ui(ui, s);
        ui.separator();
        damping_ui(ui, s);
        ui.separator();
        window_ui(ui, s);
    });
    confirm_reset_ui(ui.ctx(), s);
    if let Some(e) = &s.last_error {
        ui.colored_label(Color32::from_rgb(230, 80, 60), e);
    }
    s.probe
        .value("error", s.last_error.clone().unwrap_or_default());
}

/// The question before an e-stop is cleared: its number and source, and
/// that the robot stays idle until Start (ISO 13850: a reset does not
/// restart).
fn confirm_reset_ui(ctx: &egui::Context, s: &mut Dashboard) {
    let Some(press) = s.confirm_reset else {
        return;
    };
    let mut answer = None;
    egui::Window::new("Clear the e-stop?")
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
        .show(ctx, |ui| {
            ui.label(format!(
                "E-stop #{} (pressed by {}) is latched. Clearing it leaves the robot idle; \
                 press Start to run again.",
                press.seq,
                press.source.as_str()
            ));
            ui.horizontal(|ui| {
                if ui.button(format!("Clear e-stop #{}", press.seq)).clicked() {
                    answer = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(false);
                }
            });
        });
    match answer {
        Some(true) => s.reset_confirmed(press),
        Some(false) => s.confirm_reset = None,
        None => {}
    }
}

/// The E-STOP button: large, red, first in the bar.
pub fn estop_ui(ui: &mut Ui, s: &mut Dashboard) {
    let text = RichText::new("E-STOP")
        .strong()
        .size(18.0)
        .color(Color32::WHITE);
    let button = egui::Button::new(text)
        .fill(Color32::from_rgb(200, 30, 30))
        .min_size(egui::vec2(110.0, 34.0));
    let r = ui
        .add(button)
        .on_hover_text("Emergency stop (Space): zero velocity, latched until a confirmed Reset");
    s.probe.rect("estop", r.rect);
    if r.clicked() {
        s.control(ControlAction::Estop);
    }
}

fn bap_ui(ui: &mut Ui, s: &mut Dashboard) {
    let mut on = s.pending_bap.unwrap_or(s.params.bap);
    let r = ui
        .checkbox(&mut on, "BAP")
        .on_hover_text("Barrier artificial potential: turn the robot before the object tears off");
    s.probe.rect("bap", r.rect);
    s.probe.value("bap", s.params.bap.to_string());
    // Sent and not yet answered: a test must not click again while it is.
    s.probe.value(
        "bap_pending",
        s.pending_bap.map(|b| b.to_string()).unwrap_or_default(),
    );
    if r.changed() {
        s.pending_bap = Some(on);
        s.outbox.push(Request::PatchParams(ParamsPatch {
            bap: Some(on),
            ..ParamsPatch::default()
        }));
    }
    if s.pending_bap.is_some() {
        ui.spinner();
    }
}

fn damping_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.label("Damping:");
    let current = s.pending_damping.unwrap_or(s.params.damping_mode);
    for mode in [DampingMode::Variable, DampingMode::Low, DampingMode::High] {
        let r = ui.selectable_label(current == mode, mode.as_str());
        s.probe.rect(
            match mode {
                DampingMode::Variable => "damping_variable",
                DampingMode::Low => "damping_low",
                DampingMode::High => "damping_high",
            },
            r.rect,
        );
        if r.clicked() && current != mode {
            s.pending_damping = Some(mode);
            s.outbox.push(Request::PatchParams(ParamsPatch {
                damping_mode: Some(mode),
                ..ParamsPatch::default()
            }));
        }
    }
}

fn window_ui(ui: &mut Ui, s: &mut Dashboard) {
    let live = s.window.live;
    let label = if live { "Pause" } else { "Live" };
    let r = ui.button(label).on_hover_text(
        "Pause freezes the plots for pan and zoom (drag, scroll); recording goes on",
    );
    s.probe.rect("pause", r.rect);
    if r.clicked() {
        if live {
            s.window.frozen = s.plot_range();
        }
        s.window.live = !live;
    }
    let max_s = s.history.capacity_secs(crate::state::DEFAULT_DT_S);
    ui.add(
        egui::DragValue::new(&mut s.window.live_span_s)
            .range(0.5..=max_s)
            .speed(0.2)
            .suffix(" s"),
    )
    .on_hover_text("Width of the live window");
}
