//! What the stand-in reports beyond its velocity: the walking gait, the
//! force stand's pose, joints, feet, battery, and that it all stays
//! deterministic.

use super::body::expect;
use super::*;
use crate::go1::{CrcForm, MotorState};

const TICK_S: f64 = 0.002;

/// Steps `robot` on the 2 ms grid over (from_s, to_s], sending `cmd` each
/// tick as a client does.
fn drive(robot: &mut FakeGo1, cmd: &HighCmd, from_s: f64, to_s: f64) -> HighState {
    let mut state = robot.step(from_s);
    let ticks = ((to_s - from_s) / TICK_S).round() as u32;
    for k in 1..=ticks {
        let t_s = from_s + f64::from(k) * TICK_S;
        robot.on_cmd(cmd, t_s);
        state = robot.step(t_s);
    }
    state
}

fn force_stand(euler_rad: [f32; 3], body_height_m: f32) -> HighCmd {
    HighCmd {
        mode: Mode::FORCE_STAND,
        euler_rad,
        body_height_m,
        ..HighCmd::stand(HIGH_LEVEL_FLAG)
    }
}

fn assert_close(actual: f64, expected: f64, tolerance: f64) {
    assert!(
        (actual - expected).abs() <= tolerance,
        "{actual} is not within {tolerance} of {expected}"
    );
}

#[test]
fn walk_reports_the_commanded_gait_and_gait_0_walks_in_trot() {
    for (commanded, reported) in [(0, 1), (1, 1), (2, 2), (3, 3), (4, 4), (9, 1)] {
        let mut robot = FakeGo1::default();
        let cmd = HighCmd {
            gait: Gait(commanded),
            ..HighCmd::walk(0.1, 0.0, 0.0, HIGH_LEVEL_FLAG)
        };
        let state = drive(&mut robot, &cmd, 0.0, 0.1);
        assert_eq!(state.gait, Gait(reported), "commanded gait {commanded}");
    }
    // Any other mode reports the idle gait, whatever gait it carries.
    let mut robot = FakeGo1::default();
    let cmd = HighCmd {
        gait: Gait::TROT,
        ..force_stand([0.0; 3], 0.0)
    };
    assert_eq!(drive(&mut robot, &cmd, 0.0, 0.1).gait, Gait::IDLE);
}

#[test]
fn each_gait_has_its_own_velocity_limits() {
    let fast = |gait: Gait| {
        let mut robot = FakeGo1::new(0.0);
        let cmd = HighCmd {
            gait,
            velocity_m_per_s: [9.0, -9.0],
            yaw_speed_rad_per_s: 9.0,
            ..HighCmd::walk(0.0, 0.0, 0.0, HIGH_LEVEL_FLAG)
        };
        drive(&mut robot, &cmd, 0.0, 0.01);
        robot.velocity_body()
    };
    assert_eq!(fast(Gait::TROT), [1.5, -1.0, 4.0]);
    assert_eq!(fast(Gait::TROT_RUNNING), [3.5, -1.0, 4.0]);
    let stairs = fast(Gait::CLIMB_STAIR);
    for (actual, expected) in stairs.iter().zip([0.25, -0.15, 0.7]) {
        assert_close(*actual, expected, 1e-7);
    }
}

#[test]
fn force_stand_follows_euler_and_body_height_with_the_lag() {
    let mut robot = FakeGo1::default();
    let cmd = force_stand([0.2, -0.3, 0.4], -0.1);
    let state = drive(&mut robot, &cmd, 0.0, 0.1);
    let fraction = 1.0 - (-1.0f64).exp();
    let [roll, pitch, yaw, height] = robot.pose_body();
    assert_close(roll, 0.2 * fraction, 1e-6);
    assert_close(pitch, -0.3 * fraction, 1e-6);
    assert_close(yaw, 0.4 * fraction, 1e-6);
    assert_close(height, -0.1 * fraction, 1e-6);
    assert_eq!(state.mode, Mode::FORCE_STAND);
    let state = drive(&mut robot, &cmd, 0.1, 1.5);
    let rpy = state.imu.rpy_rad.map(f64::from);
    assert_close(rpy[0], 0.2, 1e-6);
    assert_close(rpy[1], -0.3, 1e-6);
    assert_close(rpy[2], 0.4, 1e-6);
    assert_close(f64::from(state.body_height_m), 0.18, 1e-6);
    // Force stand does not walk.
    assert_eq!(robot.pose_world(), [0.0; 3]);
    assert_eq!(state.velocity_m_per_s, [0.0; 3]);
}

#[test]
fn force_stand_is_held_to_the_sdk_ranges() {
    let mut robot = FakeGo1::new(0.0);
    let cmd = force_stand([2.0, -2.0, f32::NAN], 0.5);
    drive(&mut robot, &cmd, 0.0, 0.01);
    let [roll, pitch, yaw, height] = robot.pose_body();
    assert_close(roll, 0.75, 1e-7);
    assert_close(pitch, -0.75, 1e-7);
    assert_close(yaw, 0.0, 0.0);
    assert_close(height, 0.03, 1e-7);
    drive(&mut robot, &force_stand([0.0, 0.0, -1.0], -1.0), 0.01, 0.02);
    assert_close(robot.pose_body()[2], -0.6, 1e-7);
    assert_close(robot.pose_body()[3], -0.13, 1e-7);
}

#[test]
fn the_imu_agrees_with_the_pose() {
    let mut robot = FakeGo1::new(0.0);
    let state = drive(&mut robot, &force_stand([0.3, 0.2, -0.5], 0.0), 0.0, 0.02);
    let [w, x, y, z] = state.imu.quaternion_wxyz.map(f64::from);
    assert_close(w * w + x * x + y * y + z * z, 1.0, 1e-6);
    // Z-Y-X angles back out of the quaternion.
    let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
    let pitch = (2.0 * (w * y - z * x)).asin();
    let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
    for (angle, rpy) in [roll, pitch, yaw].iter().zip(state.imu.rpy_rad) {
        assert_close(*angle, f64::from(rpy), 1e-6);
    }
    // Gravity seen leaning: forward tilt (pitch > 0) puts it on −x.
    let [ax, ay, az] = state.imu.accelerometer_m_per_s2.map(f64::from);
    let g = 9.81;
    assert_close(ax, -g * 0.2f64.sin(), 0.021);
    assert_close(ay, g * 0.3f64.sin() * 0.2f64.cos(), 0.021);
    assert_close(az, g * 0.3f64.cos() * 0.2f64.cos(), 0.021);
}

#[test]
fn leaving_force_stand_or_going_silent_returns_to_the_standing_pose() {
    let mut robot = FakeGo1::default();
    drive(&mut robot, &force_stand([0.2, 0.2, 0.2], -0.1), 0.0, 1.0);
    // Walking ignores euler: the body levels as it walks.
    let walk = HighCmd {
        euler_rad: [0.5; 3],
        ..HighCmd::walk(0.2, 0.0, 0.0, HIGH_LEVEL_FLAG)
    };
    let state = drive(&mut robot, &walk, 1.0, 2.5);
    assert!(
        robot.pose_body().iter().all(|p| p.abs() < 1e-5),
        "{:?}",
        robot.pose_body()
    );
    assert_close(f64::from(state.body_height_m), 0.28, 1e-5);
    // Silence after a force stand: the robot stands up straight.
    drive(&mut robot, &force_stand([0.2, 0.2, 0.2], -0.1), 2.5, 3.5);
    let state = drive(&mut robot, &force_stand([0.0; 3], 0.0), 3.5, 3.5);
    assert_eq!(state.mode, Mode::FORCE_STAND);
    let mut quiet = robot.step(6.0);
    for k in 1..=100 {
        quiet = robot.step(6.0 + f64::from(k) * TICK_S);
    }
    assert_eq!((quiet.mode, quiet.gait), (Mode::IDLE, Gait::IDLE));
    assert!(robot.pose_body().iter().all(|p| p.abs() < 1e-5));
}

#[test]
fn the_feet_share_the_weight() {
    let mut robot = FakeGo1::default();
    let share = expect::MASS_KG * 9.81 / 4.0 * expect::FOOT_FORCE_UNITS_PER_N;
    let mut seen = std::collections::BTreeSet::new();
    for k in 0..200u32 {
        let state = robot.step(f64::from(k) * TICK_S);
        for (force, est) in state.foot_force.iter().zip(state.foot_force_est) {
            assert_close(f64::from(est), share, 0.5);
            assert_close(f64::from(*force), share, expect::FOOT_FORCE_NOISE + 0.5);
        }
        seen.insert(state.foot_force);
    }
    // Noisy like a sensor: the readings change.
    assert!(seen.len() > 50, "{} distinct readings", seen.len());
}

#[test]
fn twelve_joints_stand_like_a_go1() {
    let mut robot = FakeGo1::default();
    let state = robot.step(0.0);
    let l = expect::SEGMENT_M;
    for leg in 0..4 {
        let [hip, thigh, calf] = std::array::from_fn(|j| state.motor_state[leg * 3 + j]);
        for motor in [hip, thigh, calf] {
            assert_eq!(motor.mode, 0x0A);
            assert!((25..=50).contains(&motor.temperature_c), "{motor:?}");
        }
        assert_eq!(hip.q_rad, 0.0);
        // Unitree's own stand: thigh about 0.65, calf about −1.3 rad.
        assert_close(f64::from(thigh.q_rad), 0.65, 0.02);
        assert_close(f64::from(calf.q_rad), -1.30, 0.03);
        // The foot is under the hip, the body's height below it.
        let (q1, q2) = (f64::from(thigh.q_rad), f64::from(calf.q_rad));
        let foot_x = -l * q1.sin() - l * (q1 + q2).sin();
        let foot_z = -l * q1.cos() - l * (q1 + q2).cos();
        assert_close(foot_x, 0.0, 1e-6);
        assert_close(-foot_z, 0.28 + expect::LEG_OVER_BODY_HEIGHT_M, 1e-6);
        assert_close(f64::from(state.foot_position_m[leg][2]), foot_z, 1e-6);
        // The calf holds the weight; the hips push outwards on each side.
        assert!(calf.tau_est_nm > 3.0 && calf.tau_est_nm < 8.0, "{calf:?}");
        let right = leg.is_multiple_of(2);
        assert_eq!(hip.tau_est_nm > 0.0, right, "{hip:?}");
    }
    assert!(
        state.motor_state[12..]
            .iter()
            .all(|m| *m == MotorState::default())
    );
}

#[test]
fn joints_follow_the_body_height_and_go_soft_in_damping() {
    let mut robot = FakeGo1::new(0.0);
    let low = drive(&mut robot, &force_stand([0.0; 3], -0.1), 0.0, 0.01);
    let thigh = f64::from(low.motor_state[1].q_rad);
    let leg = 0.18 + expect::LEG_OVER_BODY_HEIGHT_M;
    assert_close(thigh, (leg / (2.0 * expect::SEGMENT_M)).acos(), 1e-6);
    assert_close(f64::from(low.motor_state[2].q_rad), -2.0 * thigh, 1e-6);
    let damped = drive(&mut robot, &HighCmd::damping(HIGH_LEVEL_FLAG), 0.01, 0.02);
    assert!(
        damped.motor_state[..12]
            .iter()
            .all(|m| m.mode == 0x00 && m.tau_est_nm == 0.0)
    );
}

#[test]
fn the_battery_is_charged_and_discharging() {
    let mut robot = FakeGo1::default();
    let bms = robot.step(0.0).bms;
    assert_eq!(bms.soc_percent, expect::SOC_PERCENT);
    assert_eq!(bms.status, 0x01);
    assert!(bms.current_ma < 0);
    let cells = &bms.cell_voltage_mv;
    assert!(
        cells[..expect::CELLS]
            .iter()
            .all(|mv| (3900..=4200).contains(mv))
    );
    assert!(cells[expect::CELLS..].iter().all(|mv| *mv == 0));
    let pack_mv: u32 = cells.iter().map(|mv| u32::from(*mv)).sum();
    assert!((23_000..=25_200).contains(&pack_mv), "{pack_mv} mV");
}

#[test]
fn walking_reports_its_foot_raise_height() {
    let mut robot = FakeGo1::default();
    let cmd = HighCmd {
        foot_raise_height_m: 0.02,
        ..HighCmd::walk(0.1, 0.0, 0.0, HIGH_LEVEL_FLAG)
    };
    let state = drive(&mut robot, &cmd, 0.0, 0.01);
    assert_close(f64::from(state.foot_raise_height_m), 0.10, 1e-6);
    let too_high = HighCmd {
        foot_raise_height_m: 1.0,
        ..cmd
    };
    let state = drive(&mut robot, &too_high, 0.01, 0.02);
    assert_close(f64::from(state.foot_raise_height_m), 0.11, 1e-6);
}

#[test]
fn the_same_inputs_give_the_same_bytes() {
    let run = || {
        let mut robot = FakeGo1::default();
        let mut packets = Vec::new();
        for (k, cmd) in [
            force_stand([0.1, 0.2, 0.3], -0.05),
            HighCmd::walk(0.4, 0.1, 0.5, HIGH_LEVEL_FLAG),
            HighCmd::stand(HIGH_LEVEL_FLAG),
        ]
        .iter()
        .enumerate()
        {
            let from_s = k as f64 * 0.5;
            packets.push(drive(&mut robot, cmd, from_s, from_s + 0.5).encode(CrcForm::Encrypted));
        }
        packets
    };
    assert_eq!(run(), run());
}
