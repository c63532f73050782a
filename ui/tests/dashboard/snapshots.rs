//! A few image snapshots rendered with wgpu on a software adapter
//! (lavapipe, or GL): the whole dashboard with data, and after an invalid
//! gain. `UPDATE_SNAPSHOTS=1` rewrites them under `tests/snapshots/`.

use egui_kittest::kittest::Queryable;
use tandem_ui::api::fake::synthetic_ticks;

use crate::support::live_rig;

#[test]
fn dashboard_with_telemetry() {
    let mut rig = live_rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 5000), 0);
    rig.harness.run();
    rig.harness.snapshot("dashboard_with_telemetry");
}

#[test]
fn invalid_gain_message() {
    let mut rig = live_rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 500), 0);
    let node = rig.harness.get_by_label("β");
    node.focus();
    rig.harness.run();
    rig.harness
        .key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    let node = rig.harness.get_by_label("β");
    node.type_text("-0.5");
    rig.harness.run();
    rig.harness.snapshot("invalid_gain_message");
}
