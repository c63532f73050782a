use super::*;
use crate::control::{EstopPress, EstopSource};
use crate::mighty::plausibility::{RejectReason, Rejection, SampleField};

fn record() -> TelemetryRecord {
    TelemetryRecord {
        seq: 42,
        t: 0.084,
        u_h: [3.0, -1.5, 0.25],
        v: [0.2, -0.1, 0.05],
        robot_pose: [1.0, 2.0, std::f64::consts::FRAC_PI_2],
        control: ControlMode::Running,
        ..TelemetryRecord::default()
    }
}

const STAMP: u64 = 1_766_000_000_500_000_000;

#[test]
fn the_wrench_and_the_command_keep_their_axes_in_the_body_frame() {
    let w = wrench(&record(), STAMP);
    assert_eq!(w.header.frame_id, BODY_FRAME);
    assert_eq!(w.header.stamp.sec, 1_766_000_000);
    assert_eq!(w.header.stamp.nanosec, 500_000_000);
    assert_eq!(
        (w.wrench.force.x, w.wrench.force.y, w.wrench.torque.z),
        (3.0, -1.5, 0.25)
    );
    assert_eq!((w.wrench.force.z, w.wrench.torque.x), (0.0, 0.0));
    let c = cmd_vel(&record(), STAMP);
    assert_eq!(
        (c.twist.linear.x, c.twist.linear.y, c.twist.angular.z),
        (0.2, -0.1, 0.05)
    );
}

#[test]
fn tf_chains_world_to_the_robot_to_the_object() {
    let m = tf(&record(), STAMP);
    let [robot, object] = m.transforms.as_slice() else {
        panic!("two transforms");
    };
    assert_eq!(
        (
            robot.header.frame_id.as_str(),
            robot.child_frame_id.as_str()
        ),
        (WORLD_FRAME, BODY_FRAME)
    );
    assert_eq!(
        (robot.transform.translation.x, robot.transform.translation.y),
        (1.0, 2.0)
    );
    assert!((robot.transform.rotation.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
    assert_eq!(
        (
            object.header.frame_id.as_str(),
            object.child_frame_id.as_str()
        ),
        (BODY_FRAME, OBJECT_FRAME)
    );
}

#[test]
fn diagnostics_grade_the_supervisor_and_name_the_fault() {
    let mut r = record();
    let d = diagnostics(&r, STAMP, "sim");
    assert_eq!(d.status[0].level, level::OK);
    assert_eq!(d.status[0].message, "running");
    assert_eq!(d.status[0].hardware_id, "sim");
    r.fault = Some(Fault::Overrun);
    assert_eq!(diagnostic_level(&r), level::WARN);
    r.fault = Some(Fault::SensorStale);
    let d = diagnostics(&r, STAMP, "sim");
    assert_eq!(d.status[0].level, level::ERROR);
    assert_eq!(d.status[0].message, "running, fault sensor_stale");
    r.fault = None;
    r.control = ControlMode::Estopped;
    r.estop = Some(EstopPress {
        seq: 3,
        source: EstopSource::Ros2,
    });
    let d = diagnostics(&r, STAMP, "sim");
    assert_eq!(d.status[0].level, level::ERROR);
    let value = |k: &str| {
        d.status[0]
            .values
            .iter()
            .find(|kv| kv.key == k)
            .map(|kv| kv.value.clone())
    };
    assert_eq!(value("estop_seq").as_deref(), Some("3"));
    assert_eq!(value("estop_source").as_deref(), Some("ros2"));
    assert_eq!(value("mode").as_deref(), Some("estopped"));
}

#[test]
fn the_telemetry_message_carries_the_record() {
    let mut r = record();
    r.verdict = Verdict::Rejected(Rejection {
        reason: RejectReason::Jump,
        field: SampleField::F1,
    });
    r.fault = Some(Fault::InputRejected);
    r.sample_age = Some(0.004);
    let m = telemetry(&r, STAMP);
    assert_eq!(m.seq, 42);
    assert_eq!(m.u_h, r.u_h);
    assert_eq!(m.control, "running");
    assert_eq!(m.fault, "input_rejected");
    assert_eq!(m.verdict, "rejected: jump f1");
    assert_eq!(m.damping_mode, wire_name(&r.damping_mode));
    assert!(!m.damping_mode.contains('"'));
    assert_eq!(m.sample_age_s, 0.004);
    assert!(m.state_age_s.is_nan());
    assert_eq!((m.estop_seq, m.estop_source.as_str()), (0, ""));
}
