//! The Drive panel: holding Shift+W drives, releasing Shift
//! stops, losing the window's focus stops, Space is the E-STOP while
//! driving, stale telemetry stops it, and a gamepad's deadman drives as
//! the keyboard does.

use egui::{Event, Key, Modifiers};
use egui_kittest::kittest::Queryable;
use tandem_core::control::ControlMode;
use tandem_ui::api::{ControlAction, Request};
use tandem_ui::gamepad::{Gamepad, GamepadSource};
use tandem_ui::model::drive::{DriveInput, Session};
use tandem_ui::model::hold::Due;
use tandem_ui::model::telemetry::TickRecord;

use crate::support::{Rig, live_rig};

/// Holds (or lets go of) Shift across frames, as a keyboard does.
fn shift(rig: &mut Rig, down: bool) {
    let m = if down {
        Modifiers::SHIFT
    } else {
        Modifiers::NONE
    };
    rig.harness.event(Event::ModifiersChanged(m));
}

fn key(rig: &Rig, key: Key, pressed: bool) {
    rig.harness.event(Event::Key {
        key,
        pressed,
        repeat: false,
        modifiers: Modifiers::SHIFT,
        physical_key: None,
    });
}

/// The server's telemetry says `mode`.
fn telemetry(rig: &mut Rig, mode: ControlMode, v: [f64; 3]) {
    let t = rig.harness.state().state.live.latest.map_or(0.0, |r| r.t) + 0.1;
    rig.feed.push_ticks(
        vec![TickRecord {
            control: mode,
            t,
            v,
            // A cup at rest: f_m = h(0) − f_min (the calibration trial
            // stops at a margin under 20 N).
            f_m: 48.0 - 4f64.ln(),
            ..TickRecord::default()
        }],
        0,
    );
}

fn targets(rig: &Rig) -> Vec<[f64; 3]> {
    rig.server
        .drive_sent()
        .into_iter()
        .filter_map(|d| match d {
            Due::Send(v) => Some(v),
            Due::Release => None,
        })
        .collect()
}

/// Shift+W from idle: one `POST /api/control/manual` (once the drive
/// socket is open), then forward targets within the drive's limits.
fn drive_forward(rig: &mut Rig) {
    rig.server.clear_sent();
    shift(rig, true);
    key(rig, Key::W, true);
    rig.harness.step();
    rig.harness.step();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Manual)],
        "a press from idle asks for manual drive once"
    );
    telemetry(rig, ControlMode::Manual, [0.1, 0.0, 0.0]);
    rig.harness.step();
    rig.harness.step();
    assert_eq!(rig.harness.state().state.drive.session, Session::Driving);
    let sent = targets(rig);
    assert!(sent.len() >= 2, "{sent:?}");
    // Shift comes a frame before W, as from a keyboard: rest, then forward.
    for v in &sent {
        assert!(
            v[0] >= 0.0 && v[0] <= 0.3 && v[1] == 0.0 && v[2] == 0.0,
            "{v:?}"
        );
    }
    assert!(sent[sent.len() - 1][0] > 0.0, "{sent:?}");
    assert_eq!(
        rig.server.drive_sent().last(),
        Some(&Due::Send(sent[sent.len() - 1]))
    );
}

#[test]
fn holding_shift_w_drives_and_releasing_shift_stops() {
    let mut rig = live_rig();
    drive_forward(&mut rig);
    rig.harness.get_by_label_contains("DRIVING");
    // W still down, Shift let go: a release, and no target after it.
    shift(&mut rig, false);
    rig.harness.step();
    let before = rig.server.drive_sent().len();
    rig.harness.step();
    rig.harness.step();
    let sent = rig.server.drive_sent();
    assert_eq!(sent.last(), Some(&Due::Release), "{sent:?}");
    assert_eq!(sent.len(), before, "nothing after the release");
    assert_eq!(rig.harness.state().state.drive.target, None);
    key(&rig, Key::W, false);
}

#[test]
fn losing_focus_stops_the_drive() {
    let mut rig = live_rig();
    drive_forward(&mut rig);
    // The window loses focus with Shift and W still down (no key-up comes).
    rig.harness.input_mut().focused = false;
    rig.harness.event(Event::WindowFocused(false));
    rig.harness.step();
    rig.harness.step();
    let sent = rig.server.drive_sent();
    assert_eq!(sent.last(), Some(&Due::Release), "{sent:?}");
    assert_eq!(rig.harness.state().state.drive.target, None);
    // Focus back with the keys still reported down: no drive until pressed again.
    rig.harness.input_mut().focused = true;
    rig.harness.event(Event::WindowFocused(true));
    rig.harness.step();
    rig.harness.step();
    assert_eq!(rig.server.drive_sent().last(), Some(&Due::Release));
}

#[test]
fn space_is_the_estop_while_driving_and_ends_the_drive() {
    let mut rig = live_rig();
    drive_forward(&mut rig);
    rig.server.clear_sent();
    rig.harness.event(Event::Key {
        key: Key::Space,
        pressed: true,
        repeat: false,
        modifiers: Modifiers::SHIFT,
        physical_key: None,
    });
    rig.harness.step();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Estop)],
        "Shift+Space is the E-STOP"
    );
    telemetry(&mut rig, ControlMode::Estopped, [0.0; 3]);
    rig.harness.step();
    rig.harness.step();
    assert_eq!(rig.server.drive_sent().last(), Some(&Due::Release));
    assert!(matches!(
        rig.harness.state().state.drive.session,
        Session::Stopped(_)
    ));
    // Still held: nothing is asked and nothing driven.
    rig.harness.step();
    assert!(
        !rig.server
            .commands()
            .contains(&Request::Control(ControlAction::Manual))
    );
}

/// While a text box has the keyboard, Shift+W types; it never drives.
#[test]
fn typing_in_a_text_box_never_drives() {
    let mut rig = live_rig();
    rig.harness.get_by_label("k1").click();
    rig.harness.run();
    rig.server.clear_sent();
    shift(&mut rig, true);
    key(&rig, Key::W, true);
    rig.harness.step();
    rig.harness.step();
    assert!(rig.server.drive_sent().is_empty());
    assert!(
        !rig.server
            .commands()
            .contains(&Request::Control(ControlAction::Manual))
    );
}

/// A gamepad whose deadman is held, then let go.
struct Pad(std::rc::Rc<std::cell::Cell<bool>>);

impl GamepadSource for Pad {
    fn poll(&mut self) -> Option<Gamepad> {
        Some(Gamepad {
            name: "test pad".to_owned(),
            input: DriveInput {
                deadman: self.0.get(),
                axes: [0.0, 0.0, 1.0],
            },
        })
    }
}

#[test]
fn a_gamepads_deadman_drives_and_letting_go_stops() {
    let mut rig = live_rig();
    let held = std::rc::Rc::new(std::cell::Cell::new(false));
    rig.harness
        .state_mut()
        .set_gamepad(Box::new(Pad(std::rc::Rc::clone(&held))));
    rig.harness.step();
    rig.harness.get_by_label_contains("gamepad: test pad");
    rig.server.clear_sent();
    held.set(true);
    rig.harness.step(); // holds rest: the drive socket opens
    rig.harness.step(); // open: manual drive is asked for
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Manual)]
    );
    telemetry(&mut rig, ControlMode::Manual, [0.0; 3]);
    rig.harness.step();
    let sent = targets(&rig);
    assert!(sent.iter().all(|v| v[2] > 0.0 && v[2] <= 0.6), "{sent:?}");
    assert!(!sent.is_empty());
    held.set(false);
    rig.harness.step();
    assert_eq!(rig.server.drive_sent().last(), Some(&Due::Release));
}

/// Telemetry gone quiet while driving: the drive lets go (no driving
/// blind), and fresh telemetry does not restart it without a new press.
#[test]
fn stale_telemetry_stops_the_drive() {
    let mut rig = live_rig();
    drive_forward(&mut rig);
    rig.feed.set_heartbeat(false);
    for _ in 0..8 {
        rig.harness.step(); // 2 s without telemetry
    }
    assert_eq!(rig.server.drive_sent().last(), Some(&Due::Release));
    assert_eq!(rig.harness.state().state.drive.target, None);
    rig.feed.set_heartbeat(true);
    telemetry(&mut rig, ControlMode::Manual, [0.0; 3]);
    rig.harness.step();
    rig.harness.step();
    assert_eq!(
        rig.harness.state().state.drive.target,
        None,
        "still held: no drive"
    );
}

/// The calibration trial: armed by its checkbox, the held
/// deadman turns the robot on the spot in the console's chirp and W
/// moves nothing; the panel shows how far it has played; releasing Shift
/// lets go.
#[test]
fn the_armed_calibration_trial_turns_on_the_spot_and_the_keys_do_nothing() {
    let mut rig = live_rig();
    rig.harness
        .get_by_label("calibration trial (predictive BAP)")
        .click();
    rig.harness.step();
    assert!(rig.harness.state().state.drive.calibration, "armed");
    rig.server.clear_sent();
    shift(&mut rig, true);
    key(&rig, Key::W, true);
    rig.harness.step();
    rig.harness.step();
    assert_eq!(
        rig.server.commands(),
        vec![Request::Control(ControlAction::Manual)]
    );
    telemetry(&mut rig, ControlMode::Manual, [0.0; 3]);
    for _ in 0..6 {
        rig.harness.step();
    }
    let sent = targets(&rig);
    assert!(
        sent.iter()
            .all(|v| v[0] == 0.0 && v[1] == 0.0 && v[2].abs() <= 0.2),
        "{sent:?}"
    );
    assert!(sent.iter().any(|v| v[2] > 0.0), "it turns: {sent:?}");
    rig.harness.get_by_label_contains("calibration trial: ");
    shift(&mut rig, false);
    rig.harness.step();
    rig.harness.step();
    assert_eq!(rig.server.drive_sent().last(), Some(&Due::Release));
    assert_eq!(rig.harness.state().state.drive.target, None);
    key(&rig, Key::W, false);
}
