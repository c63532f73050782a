//! BAP toggle, BAP mode, damping selector, E-STOP (click and Space), start/stop.

use egui_kittest::kittest::Queryable;
use tandem_core::control::{ControlMode, EstopPress, EstopSource};
use tandem_core::params::{BapMode, DampingMode, ParamsPatch};
use tandem_ui::api::fake::synthetic_ticks;
use tandem_ui::api::{ControlAction, Request};

use crate::support::{Rig, live_rig};

#[test]
fn bap_toggle_sends_one_patch_and_follows_the_server() {
    let mut rig = live_rig();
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
fn bap_mode_selector_sends_the_mode_and_follows_the_server() {
    let mut rig = live_rig();
    assert_eq!(rig.server.params().bap_mode, BapMode::Paper, "the default");
    rig.server.clear_sent();
    rig.harness.get_by_label("predictive").click();
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::PatchParams(ParamsPatch {
            bap_mode: Some(BapMode::Predictive),
            ..ParamsPatch::default()
        })]
    );
    assert_eq!(rig.server.params().bap_mode, BapMode::Predictive);
    assert_eq!(
        rig.harness.state().state.params.bap_mode,
        BapMode::Predictive,
        "the app shows the server's value"
    );
    // The mode in force again sends nothing; the other goes back.
    rig.server.clear_sent();
    rig.harness.get_by_label("predictive").click();
    rig.harness.run();
    assert!(rig.server.commands().is_empty());
    rig.harness.get_by_label("paper").click();
    rig.harness.run();
    assert_eq!(rig.server.params().bap_mode, BapMode::Paper);
}

#[test]
fn damping_selector_sends_the_mode_by_name() {
    let mut rig = live_rig();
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
    let mut rig = live_rig();
    rig.server.clear_sent();
    rig.harness.get_by_label("E-STOP").click();
    rig.harness.run();
    assert_only_estop_sent(&rig);
    rig.server.clear_sent();
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert_only_estop_sent(&rig);
}

/// The one request since the last `clear_sent` was `POST /api/control/estop`.
fn assert_only_estop_sent(rig: &Rig) {
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)]
    );
}

#[test]
fn space_stops_even_while_typing_a_gain() {
    let mut rig = live_rig();
    rig.harness.get_by_label("k1").focus();
    rig.harness.run();
    rig.server.clear_sent();
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert_only_estop_sent(&rig);
}

#[test]
fn start_stop_reset_post_their_routes() {
    let mut rig = live_rig();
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
            ControlAction::Reset { estop: None }
        ]
        .map(Request::Control)
    );
    assert_eq!(rig.server.control(), "reset");
}

#[test]
fn estop_stays_visible_in_a_small_window() {
    let mut rig = live_rig();
    rig.harness.set_size(egui::vec2(820.0, 500.0));
    rig.harness.run();
    let r = rig.harness.get_by_label("E-STOP").rect();
    assert!(
        r.min.x >= 0.0 && r.max.x <= 820.0 && r.max.y <= 500.0,
        "{r:?}"
    );
}

#[test]
fn dragging_the_objects_end_pulls_through_the_sim_hand_api() {
    let mut rig = live_rig();
    let view = rig
        .harness
        .state()
        .state
        .probe
        .get("topdown")
        .expect("top-down view");
    // No telemetry yet: the robot is at the origin, the view centred on it,
    // 4 m across; the object's end is 0.33 + 0.6 m ahead along x.
    let px_per_m = view.width() / 4.0;
    let end = view.center() + egui::vec2(0.93 * px_per_m, 0.0);
    rig.server.clear_sent();
    rig.harness.drag_at(end);
    rig.harness.run();
    rig.harness.hover_at(end + egui::vec2(0.25 * px_per_m, 0.0));
    rig.harness.run();
    rig.harness.drop_at(end + egui::vec2(0.25 * px_per_m, 0.0));
    rig.harness.run();
    let hands: Vec<_> = rig
        .server
        .commands()
        .into_iter()
        .filter_map(|r| match r {
            Request::SimHand(h) => Some(h),
            _ => None,
        })
        .collect();
    assert!(hands.len() >= 2, "{hands:?}");
    let pull = hands[hands.len() - 2];
    // A gentle spring: 0.1 N per point of drag (it used to be
    // 1.7 N per pixel against a cup that lets go at about 4 N sideways).
    let points = 0.25 * f64::from(px_per_m);
    assert!(
        (pull.fx - 0.1 * points).abs() < 0.3 && pull.fy.abs() < 0.3,
        "pulls forward gently ({points:.0} points): {pull:?}"
    );
    assert_eq!(
        *hands.last().expect("release"),
        tandem_ui::api::HandForce::default()
    );
}

#[test]
fn reset_of_an_estop_asks_first_and_names_its_number() {
    let mut rig = live_rig();
    let press = EstopPress {
        seq: 3,
        source: EstopSource::Rest,
    };
    let mut ticks = synthetic_ticks(0.0, 5);
    for r in &mut ticks {
        r.control = ControlMode::Estopped;
        r.estop = Some(press);
        r.v = [0.0; 3];
    }
    rig.feed.push_ticks(ticks, 0);
    rig.harness.run();
    rig.server.clear_sent();
    rig.harness.get_by_label("Reset").click();
    rig.harness.run();
    assert!(
        rig.server.commands().is_empty(),
        "nothing is sent before the operator confirms"
    );
    // Cancel sends nothing and closes the question.
    rig.harness.get_by_label("Cancel").click();
    rig.harness.run();
    assert!(rig.server.commands().is_empty());
    assert!(rig.harness.query_by_label("Clear e-stop #3").is_none());
    rig.harness.get_by_label("Reset").click();
    rig.harness.run();
    rig.harness.get_by_label("Clear e-stop #3").click();
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Reset { estop: Some(3) })]
    );
}

#[test]
fn the_operator_arms_automation_and_the_banner_says_so() {
    let mut rig = live_rig();
    // The robot's server: a script starts only while automation is armed.
    rig.server.require_automation_arming();
    // A control's reply makes the app read the state again.
    rig.harness.get_by_label("Stop").click();
    rig.harness.run();
    rig.harness.get_by_label("automation: disarmed");
    rig.server.clear_sent();
    rig.harness.get_by_label("Arm").click();
    rig.harness.run();
    rig.harness.run();
    assert_eq!(rig.server.commands(), vec![Request::Automation(true)]);
    rig.harness.get_by_label("automation: armed");
    let line = rig
        .harness
        .state()
        .state
        .probe
        .value_of("automation")
        .unwrap_or_default()
        .to_owned();
    assert!(line.contains("a script may start the robot"), "{line:?}");
    rig.harness.get_by_label("Disarm").click();
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Automation(true), Request::Automation(false)]
    );
}
