//! The MCAP channels of a recording: one per signal group, JSON messages
//! described by JSON Schemas, so Foxglove, Lichtblick and PlotJuggler plot
//! them without a plugin.

use serde::Serialize;
use tandem_core::control::{ControlMode, LinkStatus};
use tandem_core::recording::TrialEvent;
use tandem_core::telemetry::TelemetryRecord;

/// A channel: topic, schema name and its JSON Schema.
#[derive(Debug, Clone, Copy)]
pub struct ChannelDef {
    /// MCAP topic.
    pub topic: &'static str,
    /// Schema name.
    pub schema_name: &'static str,
    /// JSON Schema text.
    pub schema: &'static str,
}

macro_rules! schema {
    ($($field:literal : $ty:expr),* $(,)?) => {
        concat!(
            r#"{"type":"object","properties":{"#,
            $( "\"", $field, "\":", $ty, "," ,)*
            r#""t":{"type":"number","description":"trial time (s)"}}}"#
        )
    };
}

/// Every channel, in the order the writer registers them.
pub const CHANNELS: [ChannelDef; 6] = [
    ChannelDef {
        topic: "/control/command",
        schema_name: "tandem.Command",
        schema: schema!(
            "v": r#"{"type":"array","items":{"type":"number"},"description":"v_x, v_y (m/s), omega (rad/s)"}"#,
            "zeta": r#"{"type":"number"}"#,
            "power": r#"{"type":"number","description":"P = v.u_h (W)"}"#,
            "energy": r#"{"type":"number","description":"E (J)"}"#,
            "control": r#"{"type":"string","enum":["idle","running","estopped","detached"]}"#,
            "dt": r#"{"type":"number"}"#,
        ),
    },
    ChannelDef {
        topic: "/sensor/chambers",
        schema_name: "tandem.Chambers",
        schema: schema!(
            "f": r#"{"type":"array","items":{"type":"number"},"description":"f_1..f_4 (N)"}"#,
            "u_h": r#"{"type":"array","items":{"type":"number"},"description":"f_x, f_y (N), tau_z (N m)"}"#,
            "fresh": r#"{"type":"boolean"}"#,
        ),
    },
    ChannelDef {
        topic: "/barrier",
        schema_name: "tandem.Barrier",
        schema: schema!(
            "f_m": r#"{"type":"number"}"#,
            "W": r#"{"type":"number"}"#,
            "dW_dfm": r#"{"type":"number"}"#,
            "F_v": r#"{"type":"number"}"#,
            "barrier_violated": r#"{"type":"boolean"}"#,
            "detached": r#"{"type":"boolean"}"#,
        ),
    },
    ChannelDef {
        topic: "/pose",
        schema_name: "tandem.Pose",
        schema: schema!(
            "pose": r#"{"type":"array","items":{"type":"number"},"description":"controller pose x, y (m), theta (rad)"}"#,
            "robot_pose": r#"{"type":"array","items":{"type":"number"},"description":"robot pose x, y (m), theta (rad)"}"#,
        ),
    },
    ChannelDef {
        topic: "/links",
        schema_name: "tandem.Links",
        schema: schema!(
            "robot_link": r#"{"type":"string","enum":["ok","stale","down"]}"#,
            "sensor_link": r#"{"type":"string","enum":["ok","stale","down"]}"#,
        ),
    },
    ChannelDef {
        topic: "/events",
        schema_name: "tandem.Event",
        schema: schema!(
            "kind": r#"{"type":"string"}"#,
            "field": r#"{"type":"string"}"#,
            "from": "{}",
            "to": "{}",
        ),
    },
];

/// Index of the events channel in [`CHANNELS`].
pub const EVENTS: usize = 5;

#[derive(Serialize)]
struct Command<'a> {
    t: f64,
    v: &'a [f64; 3],
    zeta: f64,
    power: f64,
    energy: f64,
    control: ControlMode,
    dt: f64,
}

#[derive(Serialize)]
struct Chambers<'a> {
    t: f64,
    f: &'a [f64; 4],
    u_h: &'a [f64; 3],
    fresh: bool,
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct Barrier {
    t: f64,
    f_m: f64,
    W: f64,
    dW_dfm: f64,
    F_v: f64,
    barrier_violated: bool,
    detached: bool,
}

#[derive(Serialize)]
struct Pose<'a> {
    t: f64,
    pose: &'a [f64; 3],
    robot_pose: &'a [f64; 3],
}

#[derive(Serialize)]
struct Links {
    t: f64,
    robot_link: LinkStatus,
    sensor_link: LinkStatus,
}

/// The JSON of the first five channels for one record at trial time `t`,
/// appended to `out` (one buffer per channel, cleared by the caller).
pub fn encode_record(r: &TelemetryRecord, t: f64, out: &mut [Vec<u8>; 5]) {
    // Serialising plain structs of numbers into a Vec cannot fail.
    let _ = serde_json::to_writer(
        &mut out[0],
        &Command {
            t,
            v: &r.v,
            zeta: r.zeta,
            power: r.power,
            energy: r.energy,
            control: r.control,
            dt: r.dt,
        },
    );
    let _ = serde_json::to_writer(
        &mut out[1],
        &Chambers {
            t,
            f: &r.f,
            u_h: &r.u_h,
            fresh: r.sample_fresh,
        },
    );
    let _ = serde_json::to_writer(
        &mut out[2],
        &Barrier {
            t,
            f_m: r.f_m,
            W: r.w,
            dW_dfm: r.dw_dfm,
            F_v: r.f_v,
            barrier_violated: r.barrier_violated,
            detached: r.detached,
        },
    );
    let _ = serde_json::to_writer(
        &mut out[3],
        &Pose {
            t,
            pose: &r.pose,
            robot_pose: &r.robot_pose,
        },
    );
    let _ = serde_json::to_writer(
        &mut out[4],
        &Links {
            t,
            robot_link: r.robot_link,
            sensor_link: r.sensor_link,
        },
    );
}

/// The JSON of an event.
#[must_use]
pub fn encode_event(e: &TrialEvent) -> Vec<u8> {
    serde_json::to_vec(e).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_are_json_objects_naming_t() {
        for c in CHANNELS {
            let v: serde_json::Value = serde_json::from_str(c.schema).expect(c.topic);
            assert_eq!(v["type"], "object", "{}", c.topic);
            assert!(v["properties"]["t"].is_object(), "{}", c.topic);
        }
    }

    #[test]
    fn record_messages_carry_their_fields() {
        let r = TelemetryRecord {
            f: [1.0, 2.0, 3.0, 4.0],
            w: 0.5,
            ..TelemetryRecord::default()
        };
        let mut out: [Vec<u8>; 5] = Default::default();
        encode_record(&r, 1.5, &mut out);
        let chambers: serde_json::Value = serde_json::from_slice(&out[1]).expect("json");
        assert_eq!(chambers["f"], serde_json::json!([1.0, 2.0, 3.0, 4.0]));
        assert_eq!(chambers["t"], 1.5);
        let barrier: serde_json::Value = serde_json::from_slice(&out[2]).expect("json");
        assert_eq!(barrier["W"], 0.5);
        let links: serde_json::Value = serde_json::from_slice(&out[4]).expect("json");
        assert_eq!(links["robot_link"], "ok");
    }
}
