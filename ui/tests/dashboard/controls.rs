//! BAP toggle, damping selector, E-STOP (click and Space), start/stop.

use egui_kittest::kittest::Queryable;
use tandem_core::params::{DampingMode, ParamsPatch};
use tandem_ui::api::{ControlAction, Request};

use crate::support::rig;

#[test]
fn bap_toggle_sends_one_patch_and_follows_the_server() {
    let mut rig = rig();
    assert!(rig.server.params().bap, "the paper's default is on");
    rig.server.clear_sent();
    rig.harness.get_by_label("BAP").click();
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::PatchParams(ParamsPatch {
            bap: Some(false),
            ..ParamsPatch::default()
        })]
    );
    assert!(!rig.server.params().bap);
    assert!(
        !rig.harness.state().state.params.bap,
        "the app shows the server's value"
    );
    rig.harness.get_by_label("BAP").click();
    rig.harness.run();
    assert!(rig.server.params().bap);
}

#[test]
fn damping_selector_sends_the_mode_by_name() {
    let mut rig = rig();
    rig.server.clear_sent();
    for (label, mode) in [
        ("low", DampingMode::Low),
        ("high", DampingMode::High),
        ("variable", DampingMode::Variable),
    ] {
        rig.harness.get_by_label(label).click();
        rig.harness.run();
        assert_eq!(rig.server.params().damping_mode, mode);
    }
    let modes: Vec<_> = rig
        .server
        .commands()
        .into_iter()
        .map(|r| match r {
            Request::PatchParams(p) => (p.damping_mode, p.bap, p.k1),
            other => panic!("unexpected {other:?}"),
        })
        .collect();
    assert_eq!(
        modes,
        [
            (Some(DampingMode::Low), None, None),
            (Some(DampingMode::High), None, None),
            (Some(DampingMode::Variable), None, None),
        ]
    );
    // Clicking the mode already in force sends nothing.
    rig.server.clear_sent();
    rig.harness.get_by_label("variable").click();
    rig.harness.run();
    assert!(rig.server.commands().is_empty());
}

#[test]
fn estop_is_one_click_and_the_space_key() {
    let mut rig = rig();
    rig.server.clear_sent();
    rig.harness.get_by_label("E-STOP").click();
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)]
    );
    rig.server.clear_sent();
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)]
    );
}

#[test]
fn space_stops_even_while_typing_a_gain() {
    let mut rig = rig();
    rig.harness.get_by_label("k1").focus();
    rig.harness.run();
    rig.server.clear_sent();
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)]
    );
}

#[test]
fn start_stop_reset_post_their_routes() {
    let mut rig = rig();
    rig.server.clear_sent();
    for label in ["Start", "Stop", "Reset"] {
        rig.harness.get_by_label(label).click();
        rig.harness.run();
    }
    assert_eq!(
        rig.server.commands(),
        [
            ControlAction::Start,
            ControlAction::Stop,
            ControlAction::Reset
        ]
        .map(Request::Control)
    );
    assert_eq!(rig.server.control(), "reset");
}

#[test]
fn estop_stays_visible_in_a_small_window() {
    let mut rig = rig();
    rig.harness.set_size(egui::vec2(820.0, 500.0));
    rig.harness.run();
    let r = rig.harness.get_by_label("E-STOP").rect();
    assert!(
        r.min.x >= 0.0 && r.max.x <= 820.0 && r.max.y <= 500.0,
        "{r:?}"
    );
}
