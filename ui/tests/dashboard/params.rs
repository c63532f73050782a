//! The parameter editor: local validation with tandem-core's rules, live
//! apply, and the server's refusal shown next to the field.

use egui_kittest::kittest::Queryable;
use tandem_ui::api::Request;

use crate::support::live_rig;

fn type_into(rig: &mut crate::support::Rig, label: &str, text: &str) {
    let node = rig.harness.get_by_label(label);
    node.focus();
    rig.harness.run();
    rig.harness
        .key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::A);
    let node = rig.harness.get_by_label(label);
    node.type_text(text);
    rig.harness.run();
}

fn commit(rig: &mut crate::support::Rig) {
    rig.harness.key_press(egui::Key::Enter);
    rig.harness.run();
}

#[test]
fn a_valid_gain_is_applied_live() {
    let mut rig = live_rig();
    rig.server.clear_sent();
    type_into(&mut rig, "k1", "12.5");
    assert!(
        rig.server.commands().is_empty(),
        "nothing is sent while typing"
    );
    commit(&mut rig);
    let sent = rig.server.commands();
    assert_eq!(sent.len(), 1, "{sent:?}");
    assert!(matches!(sent[0], Request::PatchParams(p) if p.k1 == Some(12.5)));
    assert!((rig.server.params().k1 - 12.5).abs() < 1e-12);
}

#[test]
fn an_invalid_gain_shows_the_rule_and_sends_nothing() {
    let mut rig = live_rig();
    rig.server.clear_sent();
    type_into(&mut rig, "k1", "-4");
    rig.harness
        .get_by_label("invalid parameter `k1`: must be finite and > 0");
    commit(&mut rig);
    assert!(
        rig.server.commands().is_empty(),
        "{:?}",
        rig.server.commands()
    );
    assert!((rig.server.params().k1 - 10.0).abs() < 1e-12);
}

#[test]
fn the_servers_422_is_shown_next_to_the_field_and_nothing_else_is_sent() {
    let mut rig = live_rig();
    rig.server.fail_next_patch(
        422,
        r#"{"error":"invalid parameter `k2`: must be ≤ 5 on the robot","field":"k2","rule":"must be ≤ 5 on the robot"}"#,
    );
    rig.server.clear_sent();
    type_into(&mut rig, "k2", "9");
    commit(&mut rig);
    rig.harness
        .get_by_label("invalid parameter `k2`: must be ≤ 5 on the robot");
    // Let a few seconds pass (state polls go on): still one command only.
    for _ in 0..5 {
        rig.harness.step();
    }
    assert_eq!(
        rig.server.commands().len(),
        1,
        "{:?}",
        rig.server.commands()
    );
    assert!((rig.server.params().k2 - 1.0).abs() < 1e-12);
    let k2 = rig.harness.get_by_label("k2");
    assert_eq!(k2.value().as_deref(), Some("9"), "the refused text stays");
}

#[test]
fn a_speed_limit_above_the_robots_shows_cores_bound_and_sends_nothing() {
    let mut rig = live_rig();
    rig.server.clear_sent();
    type_into(&mut rig, "v_max", "2");
    rig.harness.get_by_label(
        "invalid parameter `v_max_xy`: must be at most 1.0 m/s (the Go1's lateral trot limit, DESIGN §5)",
    );
    commit(&mut rig);
    assert!(
        rig.server.commands().is_empty(),
        "{:?}",
        rig.server.commands()
    );
    assert!((rig.server.params().v_max_xy - 1.0).abs() < 1e-12);
}
