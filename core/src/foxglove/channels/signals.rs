//! The Tandem signal channels: one JSON message per signal group and tick,
//! the same on the Foxglove WebSocket and in the MCAP recordings
//! (one definition for both), and read back by the dashboard's
//! trial review. The messages carry the record's own typed fields, so a
//! schema generated from them cannot drift from what is written.

use serde::{Deserialize, Serialize};

use crate::control::{ControlMode, LinkStatus};
use crate::protocol::schemars::{self, JsonSchema};
use crate::telemetry::TelemetryRecord;

/// `/control/command`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Command {
    /// Time (s): trial time in a recording, tick time live.
    pub t: f64,
    /// The tick's grid index k: consecutive ticks differ by one plus the
    /// periods skipped, so a reader can tell a lost message from a late
    /// tick. Absent (0) in recordings made before the channel had it.
    #[serde(default)]
    pub seq: u64,
    /// Grid periods the loop skipped before this tick (it woke late).
    #[serde(default)]
    pub skipped: u64,
    /// v_x, v_y (m/s), omega (rad/s) in {B}.
    pub v: [f64; 3],
    /// Damping factor zeta.
    pub zeta: f64,
    /// P = v . u_h (W).
    pub power: f64,
    /// E (J).
    pub energy: f64,
    /// The control state after the tick.
    pub control: ControlMode,
    /// The dt (s) the tick integrated over.
    pub dt: f64,
}

/// `/sensor/chambers`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Chambers {
    /// Time (s).
    pub t: f64,
    /// f_1..f_4 (N).
    pub f: [f64; 4],
    /// f_x, f_y (N), tau_z (N m).
    pub u_h: [f64; 3],
    /// A new sensor sample arrived for this tick (else it was held).
    pub fresh: bool,
}

/// `/barrier`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(crate = "schemars")]
#[allow(non_snake_case)]
pub struct Barrier {
    /// Time (s).
    pub t: f64,
    /// Margin f_m (N).
    pub f_m: f64,
    /// Barrier potential W (J).
    pub W: f64,
    /// dW/df_m.
    pub dW_dfm: f64,
    /// BAP torque F_v,z (N m).
    pub F_v: f64,
    /// f_m <= 0.
    pub barrier_violated: bool,
    /// The object has left the cup.
    pub detached: bool,
    /// f_min (N) in force this tick: the line the chamber forces must
    /// stay above (paper Fig. 7). Absent in recordings made before the channel had it.
    #[serde(default)]
    pub f_min: f64,
}

/// `/pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Pose {
    /// Time (s).
    pub t: f64,
    /// Controller pose x, y (m), theta (rad).
    pub pose: [f64; 3],
    /// Robot pose x, y (m), theta (rad).
    pub robot_pose: [f64; 3],
    /// The robot's reported body velocity v_x, v_y (m/s), omega (rad/s).
    /// Absent in recordings made before the channel had it.
    #[serde(default)]
    pub robot_velocity: [f64; 3],
}

/// `/links`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Links {
    /// Time (s).
    pub t: f64,
    /// The robot link.
    pub robot_link: LinkStatus,
    /// The sensor link.
    pub sensor_link: LinkStatus,
    /// Age (s) of the held sensor sample; absent before the first (a
    /// plain number when present: Lichtblick reads no nullable types).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub sample_age: Option<f64>,
    /// Age (s) of the robot state; absent before the first.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "f64")]
    pub state_age: Option<f64>,
}

/// The record channels, in the order of [`encode_record`]'s buffers: a
/// record is whole when it had one message on each.
pub const RECORD_TOPICS: [&str; 5] = [
    "/control/command",
    "/sensor/chambers",
    "/barrier",
    "/pose",
    "/links",
];

/// The JSON of the five record channels for `r` at time `t`, appended to
/// `out` (one buffer per channel, cleared by the caller; no allocation
/// once the buffers have grown).
pub fn encode_record(r: &TelemetryRecord, t: f64, out: &mut [Vec<u8>; 5]) {
    // Serialising plain structs of numbers into a Vec cannot fail.
    let [command, chambers, barrier, pose, links] = out;
    let _ = serde_json::to_writer(
        command,
        &Command {
            t,
            seq: r.seq,
            skipped: r.skipped,
            v: r.v,
            zeta: r.zeta,
            power: r.power,
            energy: r.energy,
            control: r.control,
            dt: r.dt,
        },
    );
    let _ = serde_json::to_writer(
        chambers,
        &Chambers {
            t,
            f: r.f,
            u_h: r.u_h,
            fresh: r.sample_fresh,
        },
    );
    let _ = serde_json::to_writer(
        barrier,
        &Barrier {
            t,
            f_m: r.f_m,
            W: r.w,
            dW_dfm: r.dw_dfm,
            F_v: r.f_v,
            barrier_violated: r.barrier_violated,
            detached: r.detached,
            f_min: r.f_min,
        },
    );
    let _ = serde_json::to_writer(
        pose,
        &Pose {
            t,
            pose: r.pose,
            robot_pose: r.robot_pose,
            robot_velocity: r.robot_velocity,
        },
    );
    let _ = serde_json::to_writer(
        links,
        &Links {
            t,
            robot_link: r.robot_link,
            sensor_link: r.sensor_link,
            sample_age: r.sample_age,
            state_age: r.state_age,
        },
    );
}

/// The trial time of a message (every channel's `t`).
#[derive(Deserialize)]
struct Time {
    t: f64,
}

/// Fills `r` from one message of `topic` (one of [`RECORD_TOPICS`]);
/// whether it parsed. A later writer may add fields, never drop these.
pub fn decode_into(r: &mut TelemetryRecord, topic: &str, data: &[u8]) -> bool {
    let parse = |r: &mut TelemetryRecord| -> Option<()> {
        match topic {
            "/control/command" => {
                let m: Command = serde_json::from_slice(data).ok()?;
                (r.v, r.zeta, r.power, r.energy, r.control, r.dt) =
                    (m.v, m.zeta, m.power, m.energy, m.control, m.dt);
            }
            "/sensor/chambers" => {
                let m: Chambers = serde_json::from_slice(data).ok()?;
                (r.f, r.u_h, r.sample_fresh) = (m.f, m.u_h, m.fresh);
            }
            "/barrier" => {
                let m: Barrier = serde_json::from_slice(data).ok()?;
                (r.f_m, r.w, r.dw_dfm, r.f_v) = (m.f_m, m.W, m.dW_dfm, m.F_v);
                (r.barrier_violated, r.detached, r.f_min) =
                    (m.barrier_violated, m.detached, m.f_min);
            }
            "/pose" => {
                let m: Pose = serde_json::from_slice(data).ok()?;
                (r.pose, r.robot_pose, r.robot_velocity) = (m.pose, m.robot_pose, m.robot_velocity);
            }
            "/links" => {
                let m: Links = serde_json::from_slice(data).ok()?;
                (r.robot_link, r.sensor_link) = (m.robot_link, m.sensor_link);
                (r.sample_age, r.state_age) = (m.sample_age, m.state_age);
            }
            _ => return None,
        }
        r.t = serde_json::from_slice::<Time>(data).ok()?.t;
        Some(())
    };
    parse(r).is_some()
}
