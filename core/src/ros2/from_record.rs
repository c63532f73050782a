//! The loop's record as ROS 2 messages: the measured wrench, the
//! commanded velocity, the frames, the supervisor's diagnostics and the
//! whole record. Pure, so the participant only stamps, decimates and
//! writes; the stamp (Unix ns) comes in as a parameter.

use crate::control::{ControlMode, Fault};
use crate::foxglove::channels::scene::CUP_IN_BODY;
use crate::mighty::plausibility::Verdict;
use crate::telemetry::TelemetryRecord;

use super::msgs::{
    DiagnosticArray, DiagnosticStatus, Header, KeyValue, Quaternion, TfMessage, Transform,
    TransformStamped, Twist, TwistStamped, Vector3, Wrench, WrenchStamped, level,
};
use super::telemetry_msg::Telemetry;

/// The robot's body frame {B}: the wrench, the command and the record are
/// in it.
pub const BODY_FRAME: &str = "base_link";
/// The fixed frame the robot's reported pose is in.
pub const WORLD_FRAME: &str = "world";
/// The object's frame, where the robot holds it: the cup on the front of
/// the trunk (the Foxglove port's illustrative geometry).
pub const OBJECT_FRAME: &str = "cup";

/// The name of the supervisor's diagnostic status.
pub const DIAGNOSTIC_NAME: &str = "tandem: supervisor";

fn header(stamp_ns: u64, frame: &str) -> Header {
    Header {
        stamp: super::msgs::Time::from_unix_ns(stamp_ns),
        frame_id: frame.to_owned(),
    }
}

fn wire_name<T: serde::Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => String::new(),
    }
}

/// The person's wrench u_h = [f_x, f_y, τ_z] in {B}.
#[must_use]
pub fn wrench(r: &TelemetryRecord, stamp_ns: u64) -> WrenchStamped {
    let [fx, fy, tz] = r.u_h;
    WrenchStamped {
        header: header(stamp_ns, BODY_FRAME),
        wrench: Wrench {
            force: Vector3 {
                x: fx,
                y: fy,
                z: 0.0,
            },
            torque: Vector3 {
                x: 0.0,
                y: 0.0,
                z: tz,
            },
        },
    }
}

/// The command v = [v_x, v_y, ω] in {B} (what the controller commands; in
/// shadow mode the robot was sent the stand command instead, which the
/// record's `shadow` says).
#[must_use]
pub fn cmd_vel(r: &TelemetryRecord, stamp_ns: u64) -> TwistStamped {
    let [vx, vy, wz] = r.v;
    TwistStamped {
        header: header(stamp_ns, BODY_FRAME),
        twist: Twist {
            linear: Vector3 {
                x: vx,
                y: vy,
                z: 0.0,
            },
            angular: Vector3 {
                x: 0.0,
                y: 0.0,
                z: wz,
            },
        },
    }
}

/// `world → base_link` (the robot's reported pose) and `base_link → cup`
/// (the object's frame).
#[must_use]
pub fn tf(r: &TelemetryRecord, stamp_ns: u64) -> TfMessage {
    let [x, y, theta] = r.robot_pose;
    let [cx, cy, cz] = CUP_IN_BODY;
    TfMessage {
        transforms: vec![
            TransformStamped {
                header: header(stamp_ns, WORLD_FRAME),
                child_frame_id: BODY_FRAME.to_owned(),
                transform: Transform {
                    translation: Vector3 { x, y, z: 0.0 },
                    rotation: Quaternion::yaw(theta),
                },
            },
            TransformStamped {
                header: header(stamp_ns, BODY_FRAME),
                child_frame_id: OBJECT_FRAME.to_owned(),
                transform: Transform {
                    translation: Vector3 {
                        x: cx,
                        y: cy,
                        z: cz,
                    },
                    rotation: Quaternion::yaw(0.0),
                },
            },
        ],
    }
}

/// The diagnostic level of a record: ERROR while e-stopped, detached or
/// with a fault that halts (links down, stale or implausible sensor, a
/// non-finite output), WARN for a fault the loop rides through, else OK.
#[must_use]
pub fn diagnostic_level(r: &TelemetryRecord) -> u8 {
    if matches!(r.control, ControlMode::Estopped | ControlMode::Detached) {
        return level::ERROR;
    }
    match r.fault {
        None => level::OK,
        Some(
            Fault::Overrun | Fault::BarrierViolated | Fault::RecordingFailed | Fault::InputRejected,
        ) => level::WARN,
        Some(_) => level::ERROR,
    }
}

/// The record's verdict as one line: `accepted`, `rejected: jump f1`.
#[must_use]
pub fn verdict_line(v: Verdict) -> String {
    match v {
        Verdict::Accepted => "accepted".to_owned(),
        Verdict::Rejected(r) => format!("rejected: {} {}", r.reason.as_str(), r.field.as_str()),
        Verdict::Implausible(r) => {
            format!("implausible: {} {}", r.reason.as_str(), r.field.as_str())
        }
    }
}

/// The supervisor's state and faults as one status (`hardware_id`: the
/// backend).
#[must_use]
pub fn diagnostics(r: &TelemetryRecord, stamp_ns: u64, backend: &str) -> DiagnosticArray {
    let fault = r.fault.map(|f| wire_name(&f)).unwrap_or_default();
    let mode = r.control.as_str();
    let message = if fault.is_empty() {
        mode.to_owned()
    } else {
        format!("{mode}, fault {fault}")
    };
    let kv = |key: &str, value: String| KeyValue {
        key: key.to_owned(),
        value,
    };
    let (estop_seq, estop_source) = r.estop.map_or((0, String::new()), |p| {
        (p.seq, p.source.as_str().to_owned())
    });
    DiagnosticArray {
        header: header(stamp_ns, ""),
        status: vec![DiagnosticStatus {
            level: diagnostic_level(r),
            name: DIAGNOSTIC_NAME.to_owned(),
            message,
            hardware_id: backend.to_owned(),
            values: vec![
                kv("mode", mode.to_owned()),
                kv("fault", fault),
                kv("estop_seq", estop_seq.to_string()),
                kv("estop_source", estop_source),
                kv("robot_link", r.robot_link.as_str().to_owned()),
                kv("sensor_link", r.sensor_link.as_str().to_owned()),
                kv("verdict", verdict_line(r.verdict)),
                kv("shadow", r.shadow.to_string()),
                kv("detached", r.detached.to_string()),
                kv("seq", r.seq.to_string()),
            ],
        }],
    }
}

/// The whole record.
#[must_use]
pub fn telemetry(r: &TelemetryRecord, stamp_ns: u64) -> Telemetry {
    let (estop_seq, estop_source) = r.estop.map_or((0, String::new()), |p| {
        (p.seq, p.source.as_str().to_owned())
    });
    Telemetry {
        header: header(stamp_ns, BODY_FRAME),
        seq: r.seq,
        t: r.t,
        dt: r.dt,
        v: r.v,
        u_h: r.u_h,
        f: r.f,
        f_m: r.f_m,
        f_min: r.f_min,
        w: r.w,
        dw_dfm: r.dw_dfm,
        f_v: r.f_v,
        f_hat: r.f_hat,
        f_hat_m: r.f_hat_m,
        zeta: r.zeta,
        power: r.power,
        energy: r.energy,
        pose: r.pose,
        robot_pose: r.robot_pose,
        robot_velocity: r.robot_velocity,
        control: r.control.as_str().to_owned(),
        fault: r.fault.map(|f| wire_name(&f)).unwrap_or_default(),
        verdict: verdict_line(r.verdict),
        robot_link: r.robot_link.as_str().to_owned(),
        sensor_link: r.sensor_link.as_str().to_owned(),
        damping_mode: wire_name(&r.damping_mode),
        bap_mode: wire_name(&r.bap_mode),
        bap: r.bap,
        shadow: r.shadow,
        detached: r.detached,
        cup_detached: r.cup_detached,
        barrier_violated: r.barrier_violated,
        sample_fresh: r.sample_fresh,
        sample_age_s: r.sample_age.unwrap_or(f64::NAN),
        state_age_s: r.state_age.unwrap_or(f64::NAN),
        cmd_seq: r.cmd_seq,
        params_seq: r.params_seq,
        skipped: r.skipped,
        estop_seq,
        estop_source,
    }
}

#[cfg(test)]
#[path = "from_record_tests.rs"]
mod tests;
