//! The sign check, inside the pre-flight panel (a robot backend): its Start
//! button (on in a running shadow trial), the prompt the person at the
//! object follows, shown big, how long the force has held, Cancel, and the
//! verdict; the verdict's rows (and their overrides) are the pre-flight
//! table's, above.

use egui::{Color32, ProgressBar, RichText, Ui};
use tandem_core::control::ControlMode;
use tandem_core::protocol::sign_check::SignCheckPhase;

use crate::state::Dashboard;

const PASS: Color32 = Color32::from_rgb(80, 190, 90);
const FAIL: Color32 = Color32::from_rgb(230, 80, 60);
const PROMPT: Color32 = Color32::from_rgb(240, 200, 60);

/// Draws the section.
pub fn sign_check_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.label(RichText::new("Sign check").strong());
    let shadow_trial = s.in_shadow() == Some(true)
        && s.live
            .latest
            .is_some_and(|r| r.control == ControlMode::Running);
    let running = s.sign_check.running();
    ui.horizontal(|ui| {
        let start = ui
            .add_enabled(
                s.is_live() && shadow_trial && !running && !s.sign_check.asked,
                egui::Button::new("Run sign check"),
            )
            .on_hover_text(
                "Push forward, pull left, twist clockwise, as prompted: the server checks the \
                 signs of the force and the would-be velocity, and every chamber",
            )
            .on_disabled_hover_text(
                "runs in a shadow trial: enter shadow mode and Start, with the object on the cup",
            );
        s.probe.rect("sign_check_run", start.rect);
        if start.clicked() {
            s.start_sign_check();
        }
        if running {
            let cancel = ui.button("Cancel");
            s.probe.rect("sign_check_cancel", cancel.rect);
            if cancel.clicked() {
                s.cancel_sign_check();
            }
        }
    });
    let status = s.sign_check.status();
    s.probe.value("sign_check", status.clone());
    let colour = match s.sign_check.reply.as_ref().map(|r| r.phase) {
        Some(SignCheckPhase::Passed) => PASS,
        Some(SignCheckPhase::Failed | SignCheckPhase::Aborted) => FAIL,
        _ => ui.visuals().text_color(),
    };
    ui.label(RichText::new(status).color(colour));
    if let Some(prompt) = s.sign_check.prompt() {
        ui.label(RichText::new(prompt).size(20.0).strong().color(PROMPT));
    }
    if let Some(r) = s.sign_check.reply.as_ref().filter(|_| running) {
        let held = if r.hold_s > 0.0 {
            (r.held_s / r.hold_s).clamp(0.0, 1.0)
        } else {
            0.0
        };
        #[allow(clippy::cast_possible_truncation)] // a fraction in 0…1
        ui.add(ProgressBar::new(held as f32).text(format!(
            "held {:.1} of {:.1} s · {:.0} s left to begin",
            r.held_s,
            r.hold_s,
            (r.step_timeout_s - r.step_elapsed_s).max(0.0)
        )));
    }
    if let Some(e) = &s.sign_check.error {
        ui.label(RichText::new(e).color(FAIL));
    }
}
