//! The scenario launcher (sim): the scripted person of DESIGN §7 moving
//! the object in a straight line or an arc.

use egui::Ui;

use crate::api::{Request, ScenarioKind, ScenarioPatch, ScenarioRequest};
use crate::state::Dashboard;

/// Draws the launcher.
pub fn scenario_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.heading("Scenario");
    let f = &mut s.scenario;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut f.kind, ScenarioKind::Translate, "translate");
        ui.selectable_value(&mut f.kind, ScenarioKind::Arc, "arc");
    });
    ui.horizontal(|ui| match f.kind {
        ScenarioKind::Translate => {
            ui.label("distance");
            ui.add(
                egui::DragValue::new(&mut f.distance_m)
                    .range(-5.0..=5.0)
                    .speed(0.05)
                    .suffix(" m"),
            );
        }
        ScenarioKind::Arc => {
            ui.label("angle");
            ui.add(
                egui::DragValue::new(&mut f.angle_deg)
                    .range(-360.0..=360.0)
                    .speed(1.0)
                    .suffix("°"),
            );
        }
    });
    ui.horizontal(|ui| {
        ui.label("move time");
        ui.add(
            egui::DragValue::new(&mut f.move_time_s)
                .range(0.1..=60.0)
                .speed(0.1)
                .suffix(" s"),
        );
    });
    let translate = f.kind == ScenarioKind::Translate;
    let request = ScenarioRequest {
        scenario: f.kind,
        keys: ScenarioPatch {
            distance_m: translate.then_some(f.distance_m),
            angle_deg: (!translate).then_some(f.angle_deg),
            move_time_s: Some(f.move_time_s),
            ..ScenarioPatch::default()
        },
    };
    let sim = s.is_sim();
    let r = ui
        .add_enabled(sim, egui::Button::new("Launch"))
        .on_disabled_hover_text("scenarios run on the sim backend");
    s.probe.rect("launch", r.rect);
    if r.clicked() {
        s.outbox.push(Request::Scenario(request));
    }
}
