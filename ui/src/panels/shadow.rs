//! Shadow mode's toggle and what the controller would command: in shadow
//! the robot is sent only the stand command while the controller runs on
//! the live sensor, and the command it computed is shown beside the force.
//! The server's refusal to leave (a link not ok, the robot not standing
//! still, the controller commanding motion) is shown at the toggle.

use egui::{Color32, RichText, Ui};

use crate::model::shadow::command_line;
use crate::state::Dashboard;

const SHADOW: Color32 = Color32::from_rgb(240, 190, 40);
const BAD: Color32 = Color32::from_rgb(230, 80, 60);

/// Draws the toggle and the readout: on the robot always, on the
/// simulator while shadow is on (so it can be left; `--shadow` starts
/// either backend in it).
pub fn shadow_ui(ui: &mut Ui, s: &mut Dashboard) {
    let now = s.in_shadow();
    if !s.is_robot() && now != Some(true) {
        return;
    }
    ui.horizontal(|ui| {
        let (word, colour) = match now {
            Some(true) => ("SHADOW", SHADOW),
            Some(false) => ("live", Color32::LIGHT_GRAY),
            None => ("shadow ?", Color32::GRAY),
        };
        ui.label(RichText::new(word).color(colour).strong())
            .on_hover_text("In shadow the robot is sent only the stand command");
        s.probe
            .value("shadow", now.map_or("?", |x| if x { "on" } else { "off" }));
        let (label, tip) = if now == Some(true) {
            (
                "Go live",
                "Leave shadow: the robot gets the controller's commands (refused unless the \
                 links are ok, the robot stands still and nothing commands motion)",
            )
        } else {
            (
                "Enter shadow",
                "The controller keeps running, the robot is sent only the stand command",
            )
        };
        let enabled = s.is_live() && now.is_some() && s.shadow.asked.is_none();
        let r = ui
            .add_enabled(enabled, egui::Button::new(label))
            .on_hover_text(tip);
        s.probe.rect("shadow_toggle", r.rect);
        if r.clicked() {
            s.toggle_shadow();
        }
    });
    if let Some(why) = &s.shadow.refused {
        ui.label(RichText::new(why).color(BAD));
    }
    s.probe.value(
        "shadow_refused",
        s.shadow.refused.clone().unwrap_or_default(),
    );
    if let Some(r) = s.live.latest.as_ref().filter(|r| r.shadow) {
        let line = command_line(r);
        ui.label(RichText::new(&line).monospace().color(SHADOW));
        s.probe.value("would_command", line);
    }
    ui.separator();
}
