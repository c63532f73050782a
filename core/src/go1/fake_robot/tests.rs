use super::*;
use crate::go1::CrcForm;

const TICK_S: f64 = 0.002;

/// Steps `robot` on the 2 ms grid over (from_s, to_s].
fn run(robot: &mut FakeGo1, from_s: f64, to_s: f64) -> HighState {
    let mut state = robot.step(from_s);
    let ticks = ((to_s - from_s) / TICK_S).round() as u32;
    for k in 1..=ticks {
        state = robot.step(from_s + f64::from(k) * TICK_S);
    }
    state
}

fn assert_close(actual: f64, expected: f64, tolerance: f64) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{actual} is not within {tolerance} of {expected}"
    );
}

#[test]
fn velocity_reaches_63_percent_after_one_time_constant() {
    let mut robot = FakeGo1::default();
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, -0.5, 2.0, HIGH_LEVEL_FLAG), 0.0);
    let state = run(&mut robot, 0.0, 0.1);
    let fraction = 1.0 - (-1.0f64).exp(); // 0.632…
    let [vx, vy, wz] = robot.velocity_body();
    assert_close(vx, fraction, 1e-9);
    assert_close(vy, -0.5 * fraction, 1e-9);
    assert_close(wz, 2.0 * fraction, 1e-9);
    assert_close(f64::from(state.velocity_m_per_s[0]), fraction, 1e-6);
    assert_eq!(state.mode, Mode::WALK);
    assert_eq!(state.gait, Gait::TROT);
}

#[test]
fn time_constant_is_configurable() {
    let mut robot = FakeGo1::new(0.5);
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, 0.0, 0.0, HIGH_LEVEL_FLAG), 0.0);
    run(&mut robot, 0.0, 0.5);
    assert_close(robot.velocity_body()[0], 1.0 - (-1.0f64).exp(), 1e-9);
}

#[test]
fn stands_after_one_second_of_silence() {
    let mut robot = FakeGo1::default();
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, 0.0, 0.0, HIGH_LEVEL_FLAG), 0.0);
    let walking = run(&mut robot, 0.0, 0.99);
    assert_eq!(walking.mode, Mode::WALK);
    assert_close(robot.velocity_body()[0], 1.0, 1e-3);
    let stood = run(&mut robot, 0.99, 1.01);
    assert_eq!(stood.mode, Mode::IDLE);
    assert_eq!(stood.gait, Gait::IDLE);
    // From 1.0 s the target is 0, so the speed decays with the same lag.
    run(&mut robot, 1.01, 1.5);
    assert_close(robot.velocity_body()[0], (-5.0f64).exp(), 1e-3);
    let x_at_1_5_s = robot.pose_world()[0];
    run(&mut robot, 1.5, 3.0);
    assert!(robot.velocity_body()[0].abs() < 1e-6);
    assert_close(robot.pose_world()[0], x_at_1_5_s, 0.01);
}

#[test]
fn keeps_walking_while_commands_keep_coming() {
    let mut robot = FakeGo1::default();
    robot.step(0.0);
    for k in 0..30 {
        let t_s = f64::from(k) * 0.1;
        robot.on_cmd(&HighCmd::walk(0.5, 0.0, 0.0, HIGH_LEVEL_FLAG), t_s);
        run(&mut robot, t_s, t_s + 0.1);
    }
    assert_eq!(robot.mode(), Mode::WALK);
    assert_close(robot.velocity_body()[0], 0.5, 1e-9);
}

#[test]
fn integrates_the_pose_in_the_world_frame() {
    // Instant tracking: a circle of radius vx / wz = 1 m.
    let mut robot = FakeGo1::new(0.0);
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, 0.0, 1.0, HIGH_LEVEL_FLAG), 0.0);
    run(&mut robot, 0.0, 0.5);
    let [x, y, yaw] = robot.pose_world();
    assert_close(x, 0.5f64.sin(), 1e-6);
    assert_close(y, 1.0 - 0.5f64.cos(), 1e-6);
    assert_close(yaw, 0.5, 1e-9);
}

#[test]
fn sideways_velocity_is_in_the_body_frame() {
    let mut robot = FakeGo1::new(0.0);
    robot.silence_timeout_s = 10.0;
    robot.step(0.0);
    let quarter_turn_rad = std::f32::consts::FRAC_PI_2;
    robot.on_cmd(
        &HighCmd::walk(0.0, 0.0, quarter_turn_rad, HIGH_LEVEL_FLAG),
        0.0,
    );
    run(&mut robot, 0.0, 1.0);
    // Facing +y now, a step to the left (+vy) moves towards −x.
    robot.on_cmd(&HighCmd::walk(0.0, 0.5, 0.0, HIGH_LEVEL_FLAG), 1.0);
    let state = robot.step(2.0);
    let [x, y, yaw] = robot.pose_world();
    assert_close(x, -0.5, 1e-6);
    assert_close(y, 0.0, 1e-6);
    assert_close(yaw, f64::from(quarter_turn_rad), 1e-6);
    assert_close(
        f64::from(state.imu.rpy_rad[2]),
        f64::from(quarter_turn_rad),
        1e-6,
    );
}

#[test]
fn targets_are_clamped_to_the_trot_limits() {
    let mut robot = FakeGo1::new(0.0);
    robot.step(0.0);
    let cmd = HighCmd {
        velocity_m_per_s: [9.0, f32::NAN],
        yaw_speed_rad_per_s: -9.0,
        ..HighCmd::walk(0.0, 0.0, 0.0, HIGH_LEVEL_FLAG)
    };
    robot.on_cmd(&cmd, 0.0);
    robot.step(0.01);
    let [vx, vy, wz] = robot.velocity_body();
    assert_close(vx, 1.5, 1e-9);
    assert_close(vy, 0.0, 1e-9);
    assert_close(wz, -4.0, 1e-9);
}

#[test]
fn damping_and_stand_stop_the_robot() {
    let mut robot = FakeGo1::new(0.0);
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, 0.0, 0.0, HIGH_LEVEL_FLAG), 0.0);
    robot.step(0.1);
    robot.on_cmd(&HighCmd::damping(0x00), 0.1);
    let state = robot.step(0.2);
    assert_eq!(state.mode, Mode::DAMPING);
    assert_eq!(state.level_flag, 0x00);
    assert_close(robot.velocity_body()[0], 0.0, 1e-9);
    robot.on_cmd(&HighCmd::stand(HIGH_LEVEL_FLAG), 0.2);
    assert_eq!(robot.step(0.3).mode, Mode::IDLE);
}

#[test]
fn first_step_and_backwards_time_do_not_move_it() {
    let mut robot = FakeGo1::new(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, 0.0, 0.0, HIGH_LEVEL_FLAG), 5.0);
    robot.step(5.0);
    assert_close(robot.pose_world()[0], 0.0, 0.0);
    robot.step(5.5);
    robot.step(5.2);
    robot.step(f64::NAN);
    assert_close(robot.pose_world()[0], 0.5, 1e-9);
}

#[test]
fn a_long_gap_is_bounded_and_ends_standing() {
    let mut robot = FakeGo1::default();
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(1.0, 0.0, 0.0, HIGH_LEVEL_FLAG), 0.0);
    let state = robot.step(1.0e6);
    assert_eq!(state.mode, Mode::IDLE);
    assert!(robot.pose_world()[0].is_finite());
}

#[test]
fn state_roundtrips_through_serde() -> Result<(), serde_json::Error> {
    let mut robot = FakeGo1::default();
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(0.4, 0.1, 0.2, HIGH_LEVEL_FLAG), 0.0);
    run(&mut robot, 0.0, 0.3);
    let json = serde_json::to_string(&robot)?;
    let mut restored: FakeGo1 = serde_json::from_str(&json)?;
    // serde_json (without its `float_roundtrip` feature) may lose the last
    // bit of an f64, so compare the floats to 1e-12.
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-12);
    assert!(close(restored.pose_world, robot.pose_world));
    assert!(close(restored.velocity_body, robot.velocity_body));
    assert!(close(
        restored.target_velocity_body,
        robot.target_velocity_body
    ));
    assert_eq!(
        (
            restored.mode,
            restored.level_flag,
            restored.last_cmd_s,
            restored.last_step_s
        ),
        (
            robot.mode,
            robot.level_flag,
            robot.last_cmd_s,
            robot.last_step_s
        )
    );
    // The copy carries on like the original.
    let (a, b) = (restored.step(0.4), robot.step(0.4));
    assert_eq!((a.mode, a.gait), (b.mode, b.gait));
    assert!(close(restored.pose_world, robot.pose_world));
    Ok(())
}

#[test]
fn reported_state_survives_the_wire() {
    let mut robot = FakeGo1::default();
    robot.step(0.0);
    robot.on_cmd(&HighCmd::walk(0.5, 0.0, 1.0, HIGH_LEVEL_FLAG), 0.0);
    let state = run(&mut robot, 0.0, 0.5);
    for form in [CrcForm::Plain, CrcForm::Encrypted] {
        assert_eq!(HighState::decode(&state.encode(form)), Ok(state));
    }
    let [w, _, _, z] = state.imu.quaternion_wxyz;
    assert_close(f64::from(2.0 * z.atan2(w)), robot.pose_world()[2], 1e-6);
}
