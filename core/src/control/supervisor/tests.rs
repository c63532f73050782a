use super::*;

const DT: f64 = 0.002;

const PRESS: EstopPress = EstopPress {
    seq: 1,
    source: crate::control::EstopSource::Rest,
};

fn pull(fx: f64) -> SupervisorInput {
    SupervisorInput {
        u_h: [fx, 0.0, 0.0],
        f: [-fx / 4.0; 4],
        dt_s: DT,
        ..SupervisorInput::default()
    }
}

fn running() -> Supervisor {
    let mut s = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    s.request(ControlRequest::Start).expect("start");
    s
}

fn run_ticks(s: &mut Supervisor, input: &SupervisorInput, n: usize) -> SupervisorOutput {
    let mut out = SupervisorOutput::default();
    for _ in 0..n {
        out = s.tick(input);
    }
    out
}

#[test]
fn idle_commands_zero_and_stands() {
    let mut s = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    let out = run_ticks(&mut s, &pull(20.0), 100);
    assert_eq!(out.command, RobotCommand::STOP);
    assert_eq!(out.mode, ControlMode::Idle);
    assert!(out.tick.f_m.is_finite(), "the barrier is still evaluated");
    assert_eq!(s.controller_state().pose, [0.0; 3]);
}

#[test]
fn running_follows_the_admittance_law_exactly() {
    let mut s = running();
    let mut reference = Controller::new(Params::default()).expect("valid");
    for _ in 0..50 {
        let out = s.tick(&pull(10.0));
        let want = reference.step(&ControllerInput {
            u_h: [10.0, 0.0, 0.0],
            f: [-2.5; 4],
            dt_s: DT,
        });
        assert_eq!(out.tick, want);
        assert_eq!(out.command.velocity_body, want.v);
        assert_eq!(out.command.drive, DriveMode::Walk);
    }
}

#[test]
fn estop_zeroes_the_very_next_tick_and_latches() {
    let mut s = running();
    let moving = run_ticks(&mut s, &pull(20.0), 200);
    assert!(moving.command.velocity_body[0] > 0.05);
    s.request(ControlRequest::Estop(PRESS)).expect("estop");
    let out = s.tick(&pull(20.0));
    assert_eq!(out.command, RobotCommand::STOP);
    assert_eq!(out.tick.v, [0.0; 3]);
    assert_eq!(out.mode, ControlMode::Estopped);
    assert!(s.request(ControlRequest::Start).is_err(), "latched");
    assert_eq!(
        run_ticks(&mut s, &pull(20.0), 10).command,
        RobotCommand::STOP
    );
    s.request(ControlRequest::Reset {
        estop: Some(PRESS.seq),
    })
    .expect("reset");
    assert_eq!(s.mode(), ControlMode::Idle);
    assert_eq!(*s.controller_state(), ControllerState::default());
    s.request(ControlRequest::Start).expect("start after reset");
}

#[test]
fn stop_ramps_then_stands_and_start_resumes_from_the_ramp() {
    let mut s = running();
    let v0 = run_ticks(&mut s, &pull(20.0), 300).command.velocity_body[0];
    assert!(v0 > 0.1);
    s.request(ControlRequest::Stop).expect("stop");
    let first = s.tick(&pull(20.0));
    assert_eq!(first.mode, ControlMode::Idle);
    assert!((first.command.velocity_body[0] - (v0 - 2.0 * DT)).abs() < 1e-12);
    assert_eq!(first.command.drive, DriveMode::Walk);
    let mut prev = first.command.velocity_body[0];
    let mut ticks = 1;
    loop {
        let out = s.tick(&pull(20.0));
        ticks += 1;
        let v = out.command.velocity_body[0];
        assert!(v <= prev);
        prev = v;
        if out.command.drive == DriveMode::Stand {
            assert_eq!(out.command, RobotCommand::STOP);
            break;
        }
        assert!(ticks < 1000);
    }
    // Restart mid-ramp continues from the current command, no jump.
    let mut s = running();
    run_ticks(&mut s, &pull(20.0), 300);
    s.request(ControlRequest::Stop).expect("stop");
    let mid = run_ticks(&mut s, &pull(0.0), 10).command.velocity_body[0];
    s.request(ControlRequest::Start).expect("restart");
    let next = s.tick(&pull(0.0)).command.velocity_body[0];
    assert!(next > 0.0 && next <= mid);
}

#[test]
fn params_swap_keeps_the_admittance_state() {
    let mut s = running();
    let before = run_ticks(&mut s, &pull(20.0), 100);
    let p = Params {
        bap: false,
        damping_mode: crate::params::DampingMode::High,
        ..Params::default()
    };
    s.set_params(p).expect("valid");
    assert_eq!(s.controller_state().v, before.tick.v);
    let after = s.tick(&pull(20.0));
    assert!(
        (after.tick.zeta - 1.0).abs() < f64::EPSILON,
        "high mode next tick"
    );
    let bad = Params {
        mass_xy: -1.0,
        ..Params::default()
    };
    assert!(s.set_params(bad).is_err());
    assert!(!s.params().bap, "a refused set changes nothing");
}

#[test]
fn detachment_latches_zero_until_reset() {
    let mut s = running();
    run_ticks(&mut s, &pull(20.0), 100);
    let mut input = pull(20.0);
    input.detached = true;
    let out = s.tick(&input);
    assert_eq!(out.mode, ControlMode::Detached);
    assert_eq!(out.command, RobotCommand::STOP);
    assert!(out.detached);
    assert_eq!(out.fault, Some(Fault::Detached));
    // Still latched after the cause goes away.
    let out = s.tick(&pull(20.0));
    assert_eq!((out.mode, out.detached), (ControlMode::Detached, true));
    s.request(ControlRequest::Reset { estop: None })
        .expect("reset");
    let out = s.tick(&pull(20.0));
    assert_eq!((out.mode, out.detached), (ControlMode::Idle, false));
}

#[test]
fn stale_sensor_or_robot_link_halts_at_once() {
    for (sensor, robot) in [
        (LinkStatus::Stale, LinkStatus::Ok),
        (LinkStatus::Down, LinkStatus::Ok),
        (LinkStatus::Ok, LinkStatus::Stale),
        (LinkStatus::Ok, LinkStatus::Down),
    ] {
        let mut s = running();
        let v0 = run_ticks(&mut s, &pull(20.0), 300).command.velocity_body[0];
        assert!(v0 > 0.0);
        let mut input = pull(20.0);
        input.sensor_link = sensor;
        input.robot_link = robot;
        let out = s.tick(&input);
        assert_eq!(out.mode, ControlMode::Idle, "{sensor:?} {robot:?}");
        assert_eq!(
            out.command,
            RobotCommand::STOP,
            "zero on the first faulty tick"
        );
        assert!(out.fault.is_some());
        // Not latched: once the link is back, start works again.
        let out = s.tick(&pull(20.0));
        assert_eq!(out.command, RobotCommand::STOP);
        s.request(ControlRequest::Start).expect("start again");
        assert!(s.tick(&pull(20.0)).command.velocity_body[0] > 0.0);
    }
}

#[test]
fn a_non_finite_sample_holds_zero_and_keeps_running() {
    let mut s = running();
    run_ticks(&mut s, &pull(20.0), 100);
    let mut input = pull(20.0);
    input.f[2] = f64::NAN;
    let out = s.tick(&input);
    assert_eq!(out.command.velocity_body, [0.0; 3]);
    assert_eq!(out.fault, Some(Fault::InputRejected));
    assert_eq!(out.mode, ControlMode::Running);
    // Idle ticks clean non-finite values too.
    s.request(ControlRequest::Stop).expect("stop");
    let out = s.tick(&input);
    assert!(out.tick.f.iter().all(|x| x.is_finite()));
}

#[test]
fn link_classification() {
    assert_eq!(LinkStatus::classify(false, 0.0, 0.5), LinkStatus::Down);
    assert_eq!(LinkStatus::classify(true, 0.1, 0.5), LinkStatus::Ok);
    assert_eq!(LinkStatus::classify(true, 0.6, 0.5), LinkStatus::Stale);
    assert_eq!(
        LinkStatus::classify(true, f64::INFINITY, 0.5),
        LinkStatus::Stale
    );
}

fn with_verdict(
    mut input: SupervisorInput,
    verdict: crate::mighty::plausibility::Verdict,
) -> SupervisorInput {
    input.sensor_verdict = verdict;
    input
}

const JUMP: crate::mighty::plausibility::Rejection = crate::mighty::plausibility::Rejection {
    reason: crate::mighty::plausibility::RejectReason::Jump,
    field: crate::mighty::plausibility::SampleField::FX,
};

#[test]
fn a_rejected_sample_holds_zero_while_it_is_held_and_keeps_running() {
    use crate::mighty::plausibility::Verdict;
    let mut s = running();
    let moving = run_ticks(&mut s, &pull(20.0), 200);
    assert!(moving.command.velocity_body[0] > 0.05);
    // The gate rejected the latest sample: 417 N would otherwise apply.
    let bad = with_verdict(pull(417.0), Verdict::Rejected(JUMP));
    for _ in 0..50 {
        let out = s.tick(&bad);
        assert_eq!(out.command.velocity_body, [0.0; 3]);
        assert_eq!(out.command.drive, DriveMode::Walk);
        assert_eq!(out.fault, Some(Fault::InputRejected));
        assert_eq!(out.mode, ControlMode::Running);
        assert!(out.tick.input_rejected);
        assert_eq!(s.controller_state().v, [0.0; 3]);
    }
    // The next good sample goes on from rest, not from the old speed.
    let out = s.tick(&pull(20.0));
    assert_eq!(out.fault, None);
    assert!(out.command.velocity_body[0] > 0.0 && out.command.velocity_body[0] < 0.01);
    // While idle (ramping down) a rejection changes nothing of the ramp.
    let mut s = running();
    let v0 = run_ticks(&mut s, &pull(20.0), 300).command.velocity_body[0];
    s.request(ControlRequest::Stop).expect("stop");
    let out = s.tick(&bad);
    assert_eq!(out.mode, ControlMode::Idle);
    assert!((out.command.velocity_body[0] - (v0 - 2.0 * DT)).abs() < 1e-12);
}

#[test]
fn an_implausible_sensor_halts_like_a_stale_one() {
    use crate::mighty::plausibility::Verdict;
    let mut s = running();
    assert!(run_ticks(&mut s, &pull(20.0), 300).command.velocity_body[0] > 0.05);
    let out = s.tick(&with_verdict(pull(20.0), Verdict::Implausible(JUMP)));
    assert_eq!(out.mode, ControlMode::Idle);
    assert_eq!(out.command, RobotCommand::STOP);
    assert_eq!(out.fault, Some(Fault::SensorImplausible));
    // Not latched: plausible samples again, and start works.
    assert_eq!(s.tick(&pull(20.0)).command, RobotCommand::STOP);
    s.request(ControlRequest::Start).expect("start again");
    assert!(s.tick(&pull(20.0)).command.velocity_body[0] > 0.0);
    // The worse fault wins: rejected and detached latch detached.
    let mut input = with_verdict(pull(20.0), Verdict::Rejected(JUMP));
    input.detached = true;
    assert_eq!(s.tick(&input).fault, Some(Fault::Detached));
}

#[test]
fn a_non_finite_output_is_a_fault_that_commands_zero_and_halts() {
    let mut s = running();
    let turning = SupervisorInput {
        u_h: [40.0, 0.0, 10.0],
        f: [-10.0; 4],
        dt_s: DT,
        ..SupervisorInput::default()
    };
    let moving = run_ticks(&mut s, &turning, 1000);
    assert!(moving.command.velocity_body[0] > 0.5 && moving.command.velocity_body[2] > 0.5);
    // Finite inputs whose power v·u_h overflows: P and E are infinite.
    let huge = SupervisorInput {
        u_h: [1.5e308, 0.0, 1.5e308],
        ..turning
    };
    let out = s.tick(&huge);
    assert_eq!(out.fault, Some(Fault::NonFiniteOutput));
    assert_eq!(out.command, RobotCommand::STOP);
    assert_eq!(out.mode, ControlMode::Idle);
    let json = serde_json::to_string(&out.tick).expect("ser");
    assert!(!json.contains("null"), "no NaN or ∞ recorded: {json}");
    let state = *s.controller_state();
    assert_eq!(state.v, [0.0; 3]);
    assert!(state.energy_j.is_finite() && state.pose.iter().all(|x| x.is_finite()));
    // The next ticks are numbers again, and the robot stands.
    let out = s.tick(&turning);
    assert_eq!(out.fault, None);
    assert_eq!(out.command, RobotCommand::STOP);
}

/// A tick whose output has a non-finite part (here E) sends zero on every
/// axis, not a velocity scrubbed value by value (the tick zeroes the
/// whole command explicitly; once, only the clamping of
/// v kept the finite axes from being sent while idle walks its ramp).
#[test]
fn an_output_non_finite_anywhere_sends_zero_on_every_axis() {
    let mut s = running();
    let turning = SupervisorInput {
        u_h: [40.0, 0.0, 10.0],
        f: [-10.0; 4],
        dt_s: DT,
        ..SupervisorInput::default()
    };
    let moving = run_ticks(&mut s, &turning, 1000);
    assert!(moving.command.velocity_body[2] > 0.5, "turning");
    // E at the edge of f64: this tick's finite P·dt overflows it, while
    // v (clamped) stays a finite, non-zero command.
    let mut state = *s.controller_state();
    state.energy_j = f64::MAX;
    s.controller.set_state(state);
    let out = s.tick(&SupervisorInput {
        u_h: [1e308, 0.0, 10.0],
        ..turning
    });
    assert_eq!(out.fault, Some(Fault::NonFiniteOutput));
    assert_eq!(out.command, RobotCommand::STOP, "{:?}", out.command);
    assert_eq!(out.tick.v, [0.0; 3], "the record shows what was sent");
    assert_eq!(s.controller_state().v, [0.0; 3]);
}

#[test]
fn a_tick_that_skipped_periods_raises_overrun_unless_a_worse_fault_is_there() {
    let mut s = running();
    let on_time = run_ticks(&mut s, &pull(20.0), 100);
    assert_eq!(on_time.fault, None);
    let late = SupervisorInput {
        skipped_periods: 3,
        dt_s: 4.0 * DT,
        ..pull(20.0)
    };
    let out = s.tick(&late);
    assert_eq!(out.fault, Some(Fault::Overrun));
    // Continue: the late tick integrates its real dt and keeps running.
    assert_eq!(out.mode, ControlMode::Running);
    assert!(out.command.velocity_body[0] > on_time.command.velocity_body[0]);
    assert_eq!(s.tick(&pull(20.0)).fault, None, "the next tick on time");
    // A worse fault of the same tick is the one reported.
    let rejected = SupervisorInput {
        sensor_verdict: crate::mighty::plausibility::Verdict::Rejected(JUMP),
        ..late
    };
    assert_eq!(s.tick(&rejected).fault, Some(Fault::InputRejected));
    let stale = SupervisorInput {
        sensor_link: LinkStatus::Stale,
        ..late
    };
    assert_eq!(s.tick(&stale).fault, Some(Fault::SensorStale));
    // The barrier's alarm outranks the timing one.
    let mut s = running();
    let unsafe_grip = SupervisorInput {
        f: [-60.0; 4],
        ..late
    };
    assert_eq!(s.tick(&unsafe_grip).fault, Some(Fault::BarrierViolated));
}

#[test]
fn the_policys_hold_is_carried_out_by_the_fault_reaction() {
    // A non-finite sample with an accepted verdict: the reaction holds it
    // (zero command, admittance state zeroed), the controller never sees it.
    let mut s = running();
    assert!(run_ticks(&mut s, &pull(20.0), 200).command.velocity_body[0] > 0.05);
    let energy = s.controller_state().energy_j;
    let mut input = pull(20.0);
    input.u_h[1] = f64::INFINITY;
    let out = s.tick(&input);
    assert_eq!(fault_policy(Fault::InputRejected), FaultAction::Hold);
    assert_eq!(out.fault, Some(Fault::InputRejected));
    assert_eq!(out.command.velocity_body, [0.0; 3]);
    assert_eq!(out.mode, ControlMode::Running);
    assert!(out.tick.input_rejected);
    assert_eq!(s.controller_state().v, [0.0; 3]);
    assert!((s.controller_state().energy_j - energy).abs() < 1e-9);
    // A zero dt is refused the same way.
    let out = s.tick(&SupervisorInput {
        dt_s: 0.0,
        ..pull(20.0)
    });
    assert_eq!(out.fault, Some(Fault::InputRejected));
    assert_eq!(out.command.velocity_body, [0.0; 3]);
}
