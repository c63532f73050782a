//! The MCAP channels of a recording: one per signal group, JSON messages
//! described by JSON Schemas, so Foxglove, Lichtblick and PlotJuggler plot
//! them without a plugin.

use std::sync::OnceLock;

use serde::Serialize;
use tandem_core::control::{ControlMode, LinkStatus};
use tandem_core::protocol::reply_schema_for;
use tandem_core::protocol::schemars::{self, JsonSchema};
use tandem_core::recording::TrialEvent;
use tandem_core::telemetry::TelemetryRecord;

/// A channel: topic, schema name and its JSON Schema.
#[derive(Debug, Clone, Copy)]
pub struct ChannelDef {
    /// MCAP topic.
    pub topic: &'static str,
    /// Schema name.
    pub schema_name: &'static str,
    /// JSON Schema text, generated from the message type (issue 12).
    pub schema: &'static str,
}

/// The JSON Schema text of a channel's message type.
fn schema_text<T: JsonSchema>() -> String {
    reply_schema_for::<T>().to_string()
}

/// Every channel, in the order the writer registers them. The schemas are
/// generated from the message types below (built once), whose fields are
/// the record's own typed fields, so a schema cannot drift from what
/// [`encode_record`] writes.
pub fn channels() -> [ChannelDef; 6] {
    static SCHEMAS: OnceLock<[String; 6]> = OnceLock::new();
    let s = SCHEMAS.get_or_init(|| {
        [
            schema_text::<Command<'static>>(),
            schema_text::<Chambers<'static>>(),
            schema_text::<Barrier>(),
            schema_text::<Pose<'static>>(),
            schema_text::<Links>(),
            schema_text::<TrialEvent>(),
        ]
    });
    let def = |topic, schema_name, k: usize| ChannelDef {
        topic,
        schema_name,
        schema: &s[k],
    };
    [
        def("/control/command", "tandem.Command", 0),
        def("/sensor/chambers", "tandem.Chambers", 1),
        def("/barrier", "tandem.Barrier", 2),
        def("/pose", "tandem.Pose", 3),
        def("/links", "tandem.Links", 4),
        def("/events", "tandem.Event", EVENTS),
    ]
}

/// Index of the events channel in [`channels`].
pub const EVENTS: usize = 5;

/// `/control/command`.
#[derive(Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
struct Command<'a> {
    /// Trial time (s).
    t: f64,
    /// v_x, v_y (m/s), omega (rad/s) in {B}.
    v: &'a [f64; 3],
    /// Damping factor zeta.
    zeta: f64,
    /// P = v . u_h (W).
    power: f64,
    /// E (J).
    energy: f64,
    /// The control state after the tick.
    control: ControlMode,
    /// The dt (s) the tick integrated over.
    dt: f64,
}

/// `/sensor/chambers`.
#[derive(Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
struct Chambers<'a> {
    /// Trial time (s).
    t: f64,
    /// f_1..f_4 (N).
    f: &'a [f64; 4],
    /// f_x, f_y (N), tau_z (N m).
    u_h: &'a [f64; 3],
    /// A new sensor sample arrived for this tick (else it was held).
    fresh: bool,
}

/// `/barrier`.
#[derive(Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
#[allow(non_snake_case)]
struct Barrier {
    /// Trial time (s).
    t: f64,
    /// Margin f_m (N).
    f_m: f64,
    /// Barrier potential W (J).
    W: f64,
    /// dW/df_m.
    dW_dfm: f64,
    /// BAP torque F_v,z (N m).
    F_v: f64,
    /// f_m <= 0.
    barrier_violated: bool,
    /// The object has left the cup.
    detached: bool,
}

/// `/pose`.
#[derive(Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
struct Pose<'a> {
    /// Trial time (s).
    t: f64,
    /// Controller pose x, y (m), theta (rad).
    pose: &'a [f64; 3],
    /// Robot pose x, y (m), theta (rad).
    robot_pose: &'a [f64; 3],
}

/// `/links`.
#[derive(Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
struct Links {
    /// Trial time (s).
    t: f64,
    /// The robot link.
    robot_link: LinkStatus,
    /// The sensor link.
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
    fn every_message_conforms_to_its_generated_schema() {
        let r = TelemetryRecord {
            f: [1.0, 2.0, 3.0, 4.0],
            v: [0.1, 0.2, 0.3],
            control: ControlMode::Running,
            ..TelemetryRecord::default()
        };
        let mut out: [Vec<u8>; 5] = Default::default();
        encode_record(&r, 1.5, &mut out);
        let event = TrialEvent {
            t: 2.0,
            kind: "param",
            field: "k1",
            from: serde_json::json!(10.0),
            to: serde_json::json!(12.0),
        };
        let messages = out.iter().cloned().chain([encode_event(&event)]);
        for (c, bytes) in channels().iter().zip(messages) {
            let schema: serde_json::Value = serde_json::from_str(c.schema).expect(c.topic);
            assert_eq!(schema["type"], "object", "{}", c.topic);
            assert!(schema["properties"]["t"].is_object(), "{}", c.topic);
            let message: serde_json::Value = serde_json::from_slice(&bytes).expect("json");
            tandem_core::protocol::conformance::check(&schema, &message)
                .unwrap_or_else(|e| panic!("{}: {e}", c.topic));
        }
        // The record's enums are named by their own types.
        let command: serde_json::Value = serde_json::from_str(channels()[0].schema).expect("json");
        assert!(command.to_string().contains("\"estopped\""), "{command}");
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
