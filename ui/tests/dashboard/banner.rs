//! The state banner: its word in every state, what clears a
//! latch, the controls the transition table refuses (off, with the rule
//! as the reason), and everything but E-STOP off when the state is not
//! fresh.

use egui_kittest::kittest::Queryable;
use tandem_core::control::{ControlMode, EstopPress, EstopSource};
use tandem_core::protocol::state::{SimPerson, SimReport};
use tandem_core::sim::ScenarioKind;
use tandem_ui::api::fake::FakeFeed;
use tandem_ui::api::{ControlAction, FeedEvent, Request};
use tandem_ui::model::banner::BannerKind;
use tandem_ui::model::telemetry::TickRecord;

use crate::support::{Rig, live_rig, rig_on};

fn probe(rig: &Rig, name: &str) -> String {
    rig.harness
        .state()
        .state
        .probe
        .value_of(name)
        .unwrap_or_default()
        .to_owned()
}

fn feed_mode(rig: &mut Rig, control: ControlMode, v: [f64; 3], estop: Option<EstopPress>) {
    let record = TickRecord {
        t: 1.0,
        control,
        v,
        estop,
        detached: control == ControlMode::Detached,
        ..TickRecord::default()
    };
    rig.feed.push_ticks(vec![record], 0);
    rig.harness.run();
}

const PRESS: EstopPress = EstopPress {
    seq: 4,
    source: EstopSource::Rest,
};

#[test]
fn the_banner_names_every_controller_state() {
    let mut rig = live_rig();
    let cases = [
        (ControlMode::Idle, [0.0; 3], None, "IDLE"),
        (ControlMode::Running, [0.2, 0.0, 0.0], None, "RUNNING"),
        (ControlMode::Idle, [0.1, 0.0, 0.0], None, "STOPPING"),
        (ControlMode::Estopped, [0.0; 3], Some(PRESS), "E-STOPPED"),
        (ControlMode::Detached, [0.0; 3], None, "DETACHED"),
        (ControlMode::Manual, [0.1, 0.0, 0.0], None, "MANUAL DRIVE"),
    ];
    // Every state of the transition table has its word.
    for mode in ControlMode::ALL {
        assert!(cases.iter().any(|c| c.0 == mode), "{mode:?} has no case");
    }
    for (mode, v, estop, word) in cases {
        feed_mode(&mut rig, mode, v, estop);
        assert_eq!(probe(&rig, "banner"), word, "{mode:?} with v = {v:?}");
        assert_eq!(probe(&rig, "live"), "true");
    }
}

#[test]
fn a_latched_estop_says_what_clears_it_and_the_button_shows_the_latch() {
    let mut rig = live_rig();
    feed_mode(&mut rig, ControlMode::Estopped, [0.0; 3], Some(PRESS));
    let banner = rig.harness.state().state.banner();
    assert_eq!(banner.kind, BannerKind::Estopped);
    assert!(
        banner.detail.contains("e-stop #4 pressed by rest") && banner.detail.contains("Reset"),
        "{}",
        banner.detail
    );
    assert_eq!(probe(&rig, "estop_latched"), "true");
    rig.harness.get_by_label("E-STOPPED");
    // The transition table refuses Start while latched: off, with its rule.
    assert_eq!(probe(&rig, "start_enabled"), "false");
    let why = rig
        .harness
        .state()
        .state
        .availability(ControlAction::Start)
        .expect_err("off");
    assert!(why.contains("e-stop is latched"), "{why}");
    // Reset (which asks first) and Stop stay on.
    assert_eq!(probe(&rig, "reset_enabled"), "true");
    assert_eq!(probe(&rig, "stop_enabled"), "true");
}

#[test]
fn running_refuses_reset_and_a_second_start() {
    let mut rig = live_rig();
    feed_mode(&mut rig, ControlMode::Running, [0.2, 0.0, 0.0], None);
    let s = &rig.harness.state().state;
    let reset = s
        .availability(ControlAction::Reset { estop: None })
        .expect_err("off");
    assert!(reset.contains("stop first"), "{reset}");
    assert_eq!(
        s.availability(ControlAction::Start),
        Err("already running".into())
    );
    rig.server.clear_sent();
    // A click on a disabled button sends nothing.
    rig.harness.get_by_label("Reset").click();
    rig.harness.run();
    assert!(
        rig.server.commands().is_empty(),
        "{:?}",
        rig.server.commands()
    );
}

#[test]
fn disconnected_greys_everything_but_estop() {
    let mut rig = live_rig();
    feed_mode(&mut rig, ControlMode::Running, [0.2, 0.0, 0.0], None);
    rig.feed.set_heartbeat(false);
    rig.feed.push(FeedEvent::Closed {
        reason: "connection lost".into(),
        retry_in_s: 4.0,
    });
    rig.harness.run();
    assert_eq!(probe(&rig, "banner"), "DISCONNECTED");
    assert_eq!(probe(&rig, "live"), "false");
    for name in ["start_enabled", "stop_enabled", "reset_enabled"] {
        assert_eq!(probe(&rig, name), "false", "{name}");
    }
    rig.server.clear_sent();
    for label in ["Start", "Stop", "Reset", "BAP", "low"] {
        rig.harness.get_by_label(label).click();
        rig.harness.run();
    }
    assert!(
        rig.server.commands().is_empty(),
        "{:?}",
        rig.server.commands()
    );
    // E-STOP still sends (the REST route may reach the server).
    rig.harness.get_by_label("E-STOP").click();
    rig.harness.run();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)]
    );
}

#[test]
fn a_quiet_stream_goes_stale() {
    let mut rig = rig_on(FakeFeed::connected());
    rig.feed.push_ticks(vec![TickRecord::default()], 0);
    rig.harness.run();
    // Frames go on (the app polls the state) while no telemetry comes.
    for _ in 0..20 {
        rig.harness.step();
    }
    let s = &rig.harness.state().state;
    assert!(
        s.telemetry_age_s().is_some_and(|a| a > 1.0),
        "{:?}",
        s.telemetry_age_s()
    );
    assert_eq!(probe(&rig, "banner"), "STALE");
    assert_eq!(probe(&rig, "start_enabled"), "false");
}

#[test]
fn a_refused_token_says_how_to_get_one() {
    let mut rig = live_rig();
    rig.server.set_token_refused(true);
    for _ in 0..6 {
        rig.harness.step();
    }
    assert_eq!(probe(&rig, "banner"), "NO TOKEN");
    let banner = rig.harness.state().state.banner();
    assert!(banner.detail.contains("?token="), "{}", banner.detail);
    rig.server.set_token_refused(false);
    for _ in 0..6 {
        rig.harness.step();
    }
    assert_eq!(probe(&rig, "banner"), "IDLE");
}

#[test]
fn the_person_line_tells_who_moves_the_object() {
    let mut rig = live_rig();
    let mut report = SimReport {
        person: SimPerson::Scripted,
        scenario: ScenarioKind::Arc,
        distance_m: 1.0,
        angle_deg: 90.0,
        start_delay_s: 1.0,
        move_time_s: 3.0,
        script_s: None,
        hand_held: false,
    };
    let line = |rig: &mut Rig, r: SimReport| {
        rig.server.set_sim(Some(r));
        for _ in 0..6 {
            rig.harness.step();
        }
        probe(rig, "person")
    };
    assert_eq!(
        line(&mut rig, report),
        "person: scripted arc 90°, waiting for Start"
    );
    // Launched before Start: walking while the robot stands.
    report.script_s = Some(2.0);
    assert_eq!(
        line(&mut rig, report),
        "person: scripted arc 90°, moving now while the robot stands (2.0 / 4.0 s): \
         a start into their pull is refused"
    );
    // In its wait before the move it says how far along it is.
    report.script_s = Some(0.6);
    assert_eq!(
        line(&mut rig, report),
        "person: scripted arc 90°, 0.6 / 4.0 s (15%)"
    );
    rig.harness.get_by_label("Start").click();
    rig.harness.run();
    report.script_s = Some(2.0);
    assert_eq!(
        line(&mut rig, report),
        "person: scripted arc 90°, 2.0 / 4.0 s (50%)"
    );
    report.person = SimPerson::Operator;
    assert!(line(&mut rig, report).starts_with("person: operator, hands off"));
}

#[test]
fn a_recorder_that_cannot_write_is_said_in_the_banner() {
    let mut rig = live_rig();
    rig.server
        .set_recording_failed(Some("recording trial-1: No space left on device"));
    // A control's reply makes the app read the state again.
    rig.harness.get_by_label("Stop").click();
    for _ in 0..6 {
        rig.harness.step();
    }
    assert_eq!(
        probe(&rig, "recording"),
        "recording failed: recording trial-1: No space left on device"
    );
    rig.server.set_recording_failed(None);
    rig.harness.get_by_label("Stop").click();
    for _ in 0..6 {
        rig.harness.step();
    }
    assert_eq!(probe(&rig, "recording"), "");
}
