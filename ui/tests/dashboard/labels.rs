//! The trial-labels form: what is typed is PUT as exactly that
//! `TrialLabels`, tandem-core's rules are checked first, the server's
//! labels are shown, and Space types a space there only while the robot
//! stands still.

use egui_kittest::kittest::Queryable;
use tandem_core::control::ControlMode;
use tandem_core::protocol::trial::TrialLabels;
use tandem_ui::api::fake::synthetic_ticks;
use tandem_ui::api::{ControlAction, Request};

use crate::support::{Rig, live_rig};

fn open_form(rig: &mut Rig) {
    // Tall enough that the whole form fits below the parameters.
    rig.harness.set_size(egui::vec2(1280.0, 1100.0));
    rig.harness.run();
    rig.harness.get_by_label("Trial labels").click();
    rig.harness.run();
}

fn type_into(rig: &mut Rig, label: &str, text: &str) {
    rig.harness.get_by_label(label).focus();
    rig.harness.run();
    rig.harness.get_by_label(label).type_text(text);
    rig.harness.run();
}

#[test]
fn typed_labels_are_put_exactly_and_shown_as_the_servers() {
    let mut rig = live_rig();
    assert!(
        rig.server
            .sent()
            .iter()
            .any(|r| matches!(r, Request::GetTrial)),
        "read at connect: {:?}",
        rig.server.sent()
    );
    open_form(&mut rig);
    rig.harness.get_by_label("the server's: none");
    rig.server.clear_sent();
    type_into(&mut rig, "subject", "S 07");
    type_into(&mut rig, "condition", "bap on");
    type_into(&mut rig, "notes", "first try, dry cup");
    assert!(
        rig.server.commands().is_empty(),
        "nothing sent while typing"
    );
    rig.harness.get_by_label("Set labels").click();
    rig.harness.run();
    let want = TrialLabels {
        subject: "S 07".into(),
        condition: "bap on".into(),
        notes: "first try, dry cup".into(),
    };
    assert_eq!(rig.server.commands(), vec![Request::PutTrial(want.clone())]);
    assert_eq!(rig.server.labels(), want);
    assert!(
        rig.server
            .sent()
            .iter()
            .any(|r| matches!(r, Request::GetTrial)),
        "read back after the PUT"
    );
    rig.harness
        .get_by_label("the server's: S 07 · bap on · first try, dry cup");
    assert_eq!(rig.harness.state().state.labels.server, Some(want));
}

#[test]
fn a_label_breaking_a_rule_shows_it_and_sends_nothing() {
    let mut rig = live_rig();
    open_form(&mut rig);
    rig.server.clear_sent();
    type_into(&mut rig, "subject", &"x".repeat(201));
    rig.harness
        .get_by_label("invalid label `subject`: must be at most 200 characters");
    rig.harness.get_by_label("Set labels").click();
    rig.harness.run();
    assert!(
        rig.server.commands().is_empty(),
        "{:?}",
        rig.server.commands()
    );
    assert_eq!(rig.server.labels(), TrialLabels::default());
}

#[test]
fn space_in_a_label_box_is_a_space_only_while_the_robot_stands_still() {
    let mut rig = live_rig();
    open_form(&mut rig);
    rig.harness.get_by_label("subject").focus();
    rig.harness.run();
    rig.server.clear_sent();
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert!(
        rig.server.commands().is_empty(),
        "no e-stop while typing a label: {:?}",
        rig.server.commands()
    );
    // Running: the boxes close and Space is the E-STOP key again.
    rig.feed.push_ticks(synthetic_ticks(0.0, 5), 0);
    rig.harness.run();
    assert_eq!(
        rig.harness.state().state.live.latest.map(|r| r.control),
        Some(ControlMode::Running)
    );
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)]
    );
}
