//! Manual drive inside the supervisor: the lease, the ramp,
//! the limits, the fault rules and the e-stop.

use super::*;

const DT: f64 = 0.002;

/// An operator's message of target `v`, `age_s` old at the tick.
fn drive(v: [f64; 3], age_s: f64) -> SupervisorInput {
    SupervisorInput {
        dt_s: DT,
        drive: Some(DriveIntent { v, age_s }),
        ..SupervisorInput::default()
    }
}

fn driving() -> Supervisor {
    let mut s = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    s.request(ControlRequest::Manual).expect("idle → manual");
    s
}

/// Drives forward at the cap until the command reaches it.
fn at_speed(s: &mut Supervisor) -> SupervisorOutput {
    let cap = s.config().drive.v_max_xy;
    let mut out = SupervisorOutput::default();
    for _ in 0..400 {
        out = s.tick(&drive([cap, 0.0, 0.0], 0.0));
    }
    assert_eq!(out.command.velocity_body[0], cap);
    out
}

#[test]
fn the_drive_follows_the_operator_within_its_caps_and_walks() {
    let mut s = driving();
    let limits = s.config().drive;
    let mut prev = 0.0;
    for _ in 0..400 {
        // Asked far past the caps: held to them, reached at the drive's
        // acceleration, never the admittance law's.
        let out = s.tick(&SupervisorInput {
            u_h: [40.0, 0.0, 0.0],
            f: [-10.0; 4],
            ..drive([limits.v_max_xy, 0.0, -limits.omega_max], 0.0)
        });
        assert_eq!(out.mode, ControlMode::Manual);
        assert_eq!(out.command.drive, DriveMode::Walk);
        let vx = out.command.velocity_body[0];
        assert!(
            vx <= limits.v_max_xy && vx - prev <= limits.accel_xy * DT + 1e-12,
            "{prev} → {vx}"
        );
        assert!(out.command.velocity_body[2] >= -limits.omega_max);
        prev = vx;
    }
    assert_eq!(prev, limits.v_max_xy);
    assert!(
        s.controller_state().pose[0] > 0.0,
        "the pose integrates the drive"
    );
}

#[test]
fn a_lost_lease_ramps_from_the_next_tick_to_idle() {
    let mut s = driving();
    let before = at_speed(&mut s).command.velocity_body;
    let lease = s.config().drive.lease_s();
    // Still inside the lease: driving on.
    let out = s.tick(&drive([0.3, 0.0, 0.0], lease));
    assert_eq!(out.mode, ControlMode::Manual);
    // One tick past it: the stop ramp's first step, and idle.
    let out = s.tick(&drive([0.3, 0.0, 0.0], lease + DT));
    assert_eq!(out.mode, ControlMode::Idle);
    let ramp = StopRamp::default();
    assert_eq!(out.command.velocity_body, ramp.step(before, DT));
    // To rest within the ramp time (0.3 m/s at 2 m/s²: 0.15 s), then stand.
    let mut ticks = 1;
    let mut last = out;
    while last.command.drive == DriveMode::Walk {
        last = s.tick(&drive([0.3, 0.0, 0.0], 0.0));
        ticks += 1;
        assert!(ticks <= 80, "{:?}", last.command);
    }
    assert_eq!(last.command, RobotCommand::STOP);
    assert_eq!(
        last.mode,
        ControlMode::Idle,
        "a fresh message after the lease does not restart the drive"
    );
}

#[test]
fn no_message_a_bad_one_or_a_stale_one_never_moves_the_robot() {
    for input in [
        SupervisorInput {
            dt_s: DT,
            ..SupervisorInput::default()
        },
        drive([f64::NAN, 0.0, 0.0], 0.0),
        drive([1e9, 0.0, 0.0], 0.0),
        drive([0.1, 0.0, 0.0], 1.0),
        drive([0.1, 0.0, 0.0], f64::NAN),
    ] {
        let mut s = driving();
        let out = s.tick(&input);
        assert_eq!(out.command, RobotCommand::STOP, "{input:?}");
        assert_eq!(out.mode, ControlMode::Idle, "{input:?}");
    }
}

#[test]
fn an_estop_while_driving_is_zero_at_once_and_latched() {
    let mut s = driving();
    at_speed(&mut s);
    s.request(ControlRequest::Estop(EstopPress {
        seq: 1,
        source: crate::control::EstopSource::Dashboard,
    }))
    .expect("always");
    let out = s.tick(&drive([0.3, 0.0, 0.0], 0.0));
    assert_eq!(out.command, RobotCommand::STOP);
    assert_eq!(out.mode, ControlMode::Estopped);
    assert!(s.request(ControlRequest::Manual).is_err(), "latched");
}

#[test]
fn a_stop_ramps_and_a_halting_fault_zeroes_the_drive() {
    let mut s = driving();
    let before = at_speed(&mut s).command.velocity_body;
    s.request(ControlRequest::Stop).expect("stop");
    let out = s.tick(&drive([0.3, 0.0, 0.0], 0.0));
    assert_eq!(
        (out.mode, out.command.velocity_body),
        (ControlMode::Idle, StopRamp::default().step(before, DT))
    );
    // A lost robot link ends the drive as it ends the admittance law.
    let mut s = driving();
    at_speed(&mut s);
    let out = s.tick(&SupervisorInput {
        robot_link: LinkStatus::Down,
        ..drive([0.3, 0.0, 0.0], 0.0)
    });
    assert_eq!(out.mode, ControlMode::Idle);
    assert_eq!(out.fault, Some(Fault::RobotLinkDown));
    assert_eq!(out.command, RobotCommand::STOP);
    // The object lost while driving latches.
    let mut s = driving();
    let out = s.tick(&SupervisorInput {
        detached: true,
        ..drive([0.3, 0.0, 0.0], 0.0)
    });
    assert_eq!(
        (out.mode, out.command),
        (ControlMode::Detached, RobotCommand::STOP)
    );
}

#[test]
fn the_admittance_law_does_not_run_in_manual() {
    // A strong pull while driving at zero: the robot does not follow it.
    let mut s = driving();
    for _ in 0..200 {
        let out = s.tick(&SupervisorInput {
            u_h: [40.0, 0.0, 0.0],
            f: [-10.0; 4],
            ..drive([0.0; 3], 0.0)
        });
        assert_eq!(out.command.velocity_body, [0.0; 3]);
        assert_eq!(out.mode, ControlMode::Manual);
    }
    assert!(
        s.request(ControlRequest::Start).is_err(),
        "no start while driving"
    );
}

#[test]
fn the_drive_is_held_to_lower_admittance_limits_in_force() {
    let params = Params {
        v_max_xy: 0.2,
        ..Params::default()
    };
    let mut s = Supervisor::new(params, SupervisorConfig::default()).expect("valid");
    s.request(ControlRequest::Manual).expect("manual");
    let mut out = SupervisorOutput::default();
    for _ in 0..400 {
        // A target the drive admits (≤ its 0.3 m/s) keeps the lease, and
        // is reached only up to the controller's 0.2 m/s.
        out = s.tick(&drive([0.3, 0.0, 0.0], 0.0));
    }
    assert_eq!(out.mode, ControlMode::Manual);
    assert_eq!(out.command.velocity_body[0], 0.2);
}

#[test]
fn a_limit_lowered_mid_drive_holds_from_the_next_tick() {
    // Driving at 0.3 m/s and 0.6 rad/s, the caps are lowered under it (a
    // PATCH of v_max_xy / omega_max): the very next command is within
    // them, not a ramp down from above.
    let mut s = driving();
    let (cap, omega) = (s.config().drive.v_max_xy, s.config().drive.omega_max);
    for _ in 0..600 {
        s.tick(&drive([cap, 0.0, omega], 0.0));
    }
    let lowered = Params {
        v_max_xy: 0.1,
        omega_max: 0.2,
        ..Params::default()
    };
    s.set_params(lowered).expect("valid");
    let out = s.tick(&drive([cap, 0.0, omega], 0.0));
    assert_eq!(out.mode, ControlMode::Manual);
    let v = out.command.velocity_body;
    assert!(v[0] <= 0.1 && v[2] <= 0.2, "{v:?} past the lowered caps");
    assert!(
        v[0] > 0.09 && v[2] > 0.19,
        "{v:?}: still driving at the caps"
    );
}
