//! One file per panel; each draws from the [`Dashboard`] and queues the
//! requests it wants sent. [`dashboard_ui`] lays them out: the control bar
//! on top (E-STOP always visible), status at the bottom, parameters and
//! scenarios on the left, the top-down view on the right with the manual
//! drive under it, plots in the middle. The trial labels sit under the
//! scenarios, closed by default. On the robot the pre-flight and the
//! shadow toggle sit above the drive.

pub mod banner;
mod calibration;
mod drive;
mod labels;
mod params;
mod plots;
mod preflight;
mod recordings;
mod review;
mod scenario;
mod shadow;
mod sign_check;
mod status;
mod top_bar;
mod topdown;

pub use calibration::calibration_ui;
pub use drive::drive_ui;
pub use labels::labels_ui;
pub use params::params_ui;
pub use plots::plots_ui;
pub use preflight::preflight_ui;
pub use recordings::recordings_ui;
pub use review::{publish_view, review_ui};
pub use scenario::scenario_ui;
pub use shadow::shadow_ui;
pub use status::{automation_ui, status_details_ui, status_line_ui};
pub use top_bar::{estop_ui, top_bar_ui};
pub use topdown::topdown_ui;

use crate::state::Dashboard;

/// The whole dashboard.
pub fn dashboard_ui(ui: &mut egui::Ui, s: &mut Dashboard) {
    egui::Panel::top("top_bar").show(ui, |ui| {
        ui.add_space(4.0);
        top_bar_ui(ui, s);
        ui.add_space(2.0);
        banner::banner_ui(ui, s);
        ui.add_space(4.0);
    });
    let live = s.is_live();
    egui::Panel::bottom("status_bar").show(ui, |ui| status_line_ui(ui, s));
    egui::Panel::left("left")
        .default_size(250.0)
        .resizable(true)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                // Nothing is sent on stale state: off until it is fresh.
                ui.add_enabled_ui(live, |ui| {
                    params_ui(ui, s);
                    ui.separator();
                    scenario_ui(ui, s);
                    ui.separator();
                    labels_ui(ui, s);
                });
                ui.separator();
                recordings_ui(ui, s);
            });
        });
    egui::Panel::right("right")
        .default_size(300.0)
        .resizable(true)
        .show(ui, |ui| {
            topdown_ui(ui, s);
            ui.separator();
            egui::ScrollArea::vertical().show(ui, |ui| {
                // Who may start the robot is the first thing in sight,
                // then what holds Start and whether the robot moves at all.
                automation_ui(ui, s);
                preflight_ui(ui, s);
                shadow_ui(ui, s);
                // Positioning the robot sits beside the view it moves in.
                ui.add_enabled_ui(live, |ui| drive_ui(ui, s));
                ui.separator();
                ui.add_enabled_ui(live, |ui| calibration_ui(ui, s));
                ui.separator();
                status_details_ui(ui, s);
            });
        });
    egui::CentralPanel::default().show(ui, |ui| {
        review_ui(ui, s);
        plots_ui(ui, s);
        if !live && s.review.is_none() {
            stale_veil(ui, s);
        }
    });
    publish_view(s);
}

/// Greys the live plots and says they are old: drawn over them, so the
/// last picture stays readable but cannot pass for a live one.
fn stale_veil(ui: &egui::Ui, s: &Dashboard) {
    let rect = ui.max_rect();
    let painter = ui.painter();
    painter.rect_filled(rect, 0.0, egui::Color32::from_black_alpha(140));
    let age = s
        .telemetry_age_s()
        .map_or("no telemetry yet".to_owned(), |a| {
            format!("no telemetry for {a:.0} s")
        });
    painter.text(
        rect.center_top() + egui::vec2(0.0, 40.0),
        egui::Align2::CENTER_CENTER,
        format!("STALE: {age}"),
        egui::FontId::proportional(24.0),
        egui::Color32::from_rgb(255, 220, 120),
    );
}
