use super::*;

/// A record of a cup at rest: f_m = h(0) − f_min = 48 − ln 4 N.
fn record(control: ControlMode, t: f64, pose: [f64; 3]) -> TickRecord {
    TickRecord {
        control,
        t,
        robot_pose: pose,
        f_m: 48.0 - 4f64.ln(),
        ..TickRecord::default()
    }
}

const LIMITS: (f64, f64) = (0.3, 0.6);

fn forward() -> DriveInput {
    DriveInput {
        deadman: true,
        axes: [1.0, 0.0, 0.0],
    }
}

#[test]
fn keys_map_to_axes_and_shift_is_the_deadman() {
    use egui::Key;
    let i = DriveInput::keys(true, |k| matches!(k, Key::W | Key::D | Key::Q));
    assert_eq!(
        i,
        DriveInput {
            deadman: true,
            axes: [1.0, -1.0, 1.0]
        }
    );
    let both = DriveInput::keys(false, |k| matches!(k, Key::W | Key::S));
    assert_eq!(both.axes[0], 0.0, "W and S cancel");
    assert!(!both.deadman);
    // Either source's deadman drives; neither gives nothing.
    let pad = DriveInput {
        deadman: true,
        axes: [0.0, 0.5, 0.0],
    };
    assert_eq!(both.or(pad), pad);
    assert_eq!(
        DriveInput {
            deadman: false,
            axes: [1.0; 3]
        }
        .or(DriveInput::default()),
        DriveInput::default()
    );
}

/// A press while idle asks for manual once; the target is held while
/// entering and driving; a release lets go at once.
#[test]
fn a_press_from_idle_asks_for_manual_once_and_a_release_lets_go() {
    let mut d = DriveState::default();
    let idle = record(ControlMode::Idle, 0.0, [0.0; 3]);
    let req = d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.0);
    assert_eq!(req, Some(ControlAction::Manual));
    assert_eq!(d.target, Some([0.15, 0.0, 0.0]), "half speed by default");
    assert_eq!(
        d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.05),
        None,
        "asked once"
    );
    let manual = record(ControlMode::Manual, 0.1, [0.0; 3]);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.1);
    assert_eq!(d.session, Session::Driving);
    d.speed = 1.0;
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.12);
    assert_eq!(
        d.target,
        Some([0.3, 0.0, 0.0]),
        "full speed is the limit, never above"
    );
    d.frame(
        DriveInput::default(),
        true,
        true,
        Some(&manual),
        true,
        LIMITS,
        0.14,
    );
    assert_eq!((d.target, &d.session), (None, &Session::Off));
}

/// Losing focus lets go, even with the deadman still down.
#[test]
fn losing_focus_lets_go() {
    let mut d = DriveState::default();
    let manual = record(ControlMode::Manual, 0.0, [0.0; 3]);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.0);
    assert!(d.target.is_some());
    d.frame(forward(), false, true, Some(&manual), true, LIMITS, 0.02);
    assert_eq!(d.target, None);
    assert!(!d.is_held());
}

/// A drive the server ends (lease lost, e-stop) is not restarted while
/// the deadman stays down, and a mode that forbids manual drive sends
/// nothing and says why.
#[test]
fn an_ended_or_forbidden_drive_holds_nothing_until_pressed_again() {
    let mut d = DriveState::default();
    let manual = record(ControlMode::Manual, 0.0, [0.0; 3]);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.0);
    let estopped = record(ControlMode::Estopped, 0.1, [0.0; 3]);
    assert_eq!(
        d.frame(forward(), true, true, Some(&estopped), true, LIMITS, 0.1),
        None
    );
    assert_eq!(d.target, None);
    assert!(
        matches!(&d.session, Session::Stopped(why) if why.contains("estopped")),
        "{:?}",
        d.session
    );
    // Back to idle with the deadman still down: nothing is asked.
    let idle = record(ControlMode::Idle, 0.2, [0.0; 3]);
    assert_eq!(
        d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.2),
        None
    );
    assert_eq!(d.target, None);
    // A press while e-stopped: refused here with the table's rule.
    let mut d = DriveState::default();
    assert_eq!(
        d.frame(forward(), true, true, Some(&estopped), true, LIMITS, 0.0),
        None
    );
    assert!(
        matches!(&d.session, Session::Stopped(why) if why.starts_with("not from estopped")),
        "{:?}",
        d.session
    );
    let running = record(ControlMode::Running, 0.0, [0.0; 3]);
    let mut d = DriveState::default();
    assert_eq!(
        d.frame(forward(), true, true, Some(&running), true, LIMITS, 0.0),
        None
    );
    assert_eq!(d.target, None);
    // No telemetry: nothing.
    let mut d = DriveState::default();
    assert_eq!(
        d.frame(forward(), true, true, None, true, LIMITS, 0.0),
        None
    );
    assert_eq!(d.target, None);
}

/// A refused request, or one that never takes effect, stops the press.
#[test]
fn a_refused_or_unanswered_entry_stops() {
    let mut d = DriveState::default();
    let idle = record(ControlMode::Idle, 0.0, [0.0; 3]);
    d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.0);
    d.refused("409: manual drive is entered from idle only");
    assert_eq!(d.target, None);
    d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.1);
    assert_eq!(d.target, None, "stays stopped while held");
    let mut d = DriveState::default();
    d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.0);
    d.frame(
        forward(),
        true,
        true,
        Some(&idle),
        true,
        LIMITS,
        ENTRY_TIMEOUT_S + 0.01,
    );
    assert_eq!(d.target, None);
}

/// The measured velocity is the pose's change in the body frame.
#[test]
fn the_measured_velocity_is_in_the_body_frame() {
    let mut d = DriveState::default();
    let heading = std::f64::consts::FRAC_PI_2; // facing +y
    d.frame(
        DriveInput::default(),
        true,
        true,
        Some(&record(ControlMode::Manual, 0.0, [0.0, 0.0, heading])),
        true,
        LIMITS,
        0.0,
    );
    d.frame(
        DriveInput::default(),
        true,
        true,
        Some(&record(
            ControlMode::Manual,
            0.2,
            [0.0, 0.04, heading + 0.02],
        )),
        true,
        LIMITS,
        0.2,
    );
    let m = d.measured.expect("measured");
    assert!(
        (m[0] - 0.2).abs() < 1e-4 && m[1].abs() < 3e-3 && (m[2] - 0.1).abs() < 1e-9,
        "{m:?}"
    );
}

#[test]
fn limits_come_from_the_hello_then_the_report_then_the_defaults() {
    assert_eq!(limits(None, None), (0.3, 0.6));
    assert_eq!(limits(None, Some((0.2, 0.4))), (0.2, 0.4));
    assert_eq!(limits(Some((0.1, 0.2)), Some((0.2, 0.4))), (0.1, 0.2));
}

/// The request waits for the drive socket: the server's entry holds still
/// for one lease waiting for a target, so a socket still opening would
/// lose the drive at once. The target is held meanwhile (it opens the
/// socket); a socket that never opens gives up.
#[test]
fn the_entry_waits_for_the_drive_socket() {
    let mut d = DriveState::default();
    let idle = record(ControlMode::Idle, 0.0, [0.0; 3]);
    assert_eq!(
        d.frame(forward(), true, true, Some(&idle), false, LIMITS, 0.0),
        None
    );
    assert!(
        d.target.is_some(),
        "held, so the transport opens the socket"
    );
    assert_eq!(
        d.frame(forward(), true, true, Some(&idle), false, LIMITS, 0.5),
        None
    );
    assert_eq!(
        d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.6),
        Some(ControlAction::Manual)
    );
    // The answer's timeout counts from the request, not the press.
    d.frame(
        forward(),
        true,
        true,
        Some(&idle),
        true,
        LIMITS,
        0.6 + ENTRY_TIMEOUT_S - 0.01,
    );
    assert!(d.target.is_some());
    let mut d = DriveState::default();
    d.frame(forward(), true, true, Some(&idle), false, LIMITS, 0.0);
    d.frame(
        forward(),
        true,
        true,
        Some(&idle),
        false,
        LIMITS,
        CONNECT_TIMEOUT_S + 0.01,
    );
    assert_eq!(d.target, None);
    assert!(matches!(&d.session, Session::Stopped(why) if why.contains("did not open")));
}

/// Telemetry gone stale while driving: no target, and fresh telemetry
/// again does not restart the drive without a new press.
#[test]
fn a_drive_without_live_telemetry_stops_until_pressed_again() {
    let mut d = DriveState::default();
    let manual = record(ControlMode::Manual, 0.0, [0.0; 3]);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.0);
    assert!(d.target.is_some());
    d.frame(forward(), true, false, Some(&manual), true, LIMITS, 1.5);
    assert_eq!(d.target, None);
    assert!(matches!(&d.session, Session::Stopped(why) if why.contains("not live")));
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 1.6);
    assert_eq!(d.target, None, "live again, still held: no drive");
    d.frame(
        DriveInput::default(),
        true,
        true,
        Some(&manual),
        true,
        LIMITS,
        1.7,
    );
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 1.8);
    assert!(d.target.is_some(), "a new press drives");
}

/// Armed, a held deadman plays the calibration chirp as a turn on the
/// spot whatever the axes say: still while entering, then ω(t) of the
/// chirp from the first driven frame, within the limits; past its length
/// it holds still; a release lets go and the next press starts it again.
#[test]
fn the_calibration_trial_turns_on_the_spot_while_the_deadman_is_held() {
    let mut d = DriveState {
        calibration: true,
        ..DriveState::default()
    };
    let idle = record(ControlMode::Idle, 0.0, [0.0; 3]);
    let manual = record(ControlMode::Manual, 0.1, [0.0; 3]);
    let req = d.frame(forward(), true, true, Some(&idle), true, LIMITS, 0.0);
    assert_eq!(req, Some(ControlAction::Manual));
    assert_eq!(d.target, Some([0.0; 3]), "still while entering");
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 1.0);
    assert_eq!(d.target, Some([0.0, 0.0, CONSOLE_CHIRP.omega_at(0.0)]));
    assert_eq!(d.calibration_s(1.0), Some(0.0));
    let mut peak = 0.0f64;
    for k in 1..=400 {
        let t = f64::from(k) * 0.1;
        d.frame(forward(), true, true, Some(&manual), true, LIMITS, 1.0 + t);
        let [vx, vy, w] = d.target.expect("driving");
        assert_eq!((vx, vy), (0.0, 0.0), "the keys do not drive");
        peak = peak.max(w.abs());
        if t < CONSOLE_CHIRP.duration_s {
            // t as the clock gives it: (1 + t) − 1.
            assert!((w - CONSOLE_CHIRP.omega_at(t)).abs() < 1e-12, "{t}: {w}");
        }
    }
    assert!(peak > 0.1 && peak <= LIMITS.1, "{peak}");
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 42.0);
    assert_eq!(d.target, Some([0.0; 3]), "done: still");
    // A release lets go; the next press plays it from the start.
    d.frame(
        DriveInput::default(),
        true,
        true,
        Some(&manual),
        true,
        LIMITS,
        43.0,
    );
    assert_eq!(d.target, None);
    assert_eq!(d.calibration_s(43.0), None);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 50.0);
    assert_eq!(d.target, Some([0.0, 0.0, CONSOLE_CHIRP.omega_at(0.0)]));
    // Disarmed, the keys drive again.
    d.calibration = false;
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 41.0);
    assert_eq!(d.target, Some([0.15, 0.0, 0.0]));
}

/// The guard: once the cup's margin falls below 20 N the turn stops, as
/// if the deadman were let go, and says why; the keys never trip it.
#[test]
fn the_calibration_turn_stops_when_the_cups_margin_nears_its_limit() {
    let mut d = DriveState {
        calibration: true,
        ..DriveState::default()
    };
    let manual = record(ControlMode::Manual, 0.1, [0.0; 3]);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.0);
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.5);
    assert!(d.target.is_some(), "driving");
    let strained = TickRecord {
        f_m: 19.0,
        ..manual
    };
    d.frame(forward(), true, true, Some(&strained), true, LIMITS, 0.6);
    assert_eq!(d.target, None, "stopped");
    assert!(
        matches!(&d.session, Session::Stopped(why) if why.contains("19.0 N")),
        "{:?}",
        d.session
    );
    // Held on, it stays stopped even once the margin recovers.
    d.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.7);
    assert_eq!(d.target, None);
    // Driving by the keys, a strained cup is the barrier's business.
    let mut keys = DriveState::default();
    keys.frame(forward(), true, true, Some(&manual), true, LIMITS, 0.0);
    keys.frame(forward(), true, true, Some(&strained), true, LIMITS, 0.5);
    assert!(keys.target.is_some_and(|t| t[0] > 0.0), "{:?}", keys.target);
}

#[test]
fn the_console_chirp_is_the_trials_within_the_drives_defaults() {
    let d = DriveLimits::default();
    let a = CONSOLE_CHIRP.amplitude_rad;
    assert!((a - 0.5f64.to_radians()).abs() < 1e-15);
    let peak_rate = a * std::f64::consts::TAU * CONSOLE_CHIRP.end_hz;
    let peak_accel = peak_rate * std::f64::consts::TAU * CONSOLE_CHIRP.end_hz;
    assert!(peak_rate < d.omega_max, "{peak_rate}");
    assert!(peak_accel < d.accel_yaw, "{peak_accel}");
}
