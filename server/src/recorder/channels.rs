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

use super::mcap_schema::for_mcap;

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

/// The JSON Schema text of a channel's message type, in the subset every
/// MCAP tool reads ([`for_mcap`]).
fn schema_text<T: JsonSchema>() -> String {
    for_mcap(reply_schema_for::<T>()).to_string()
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
            field: "k1".into(),
            from: "10".into(),
            to: "12".into(),
            ..TrialEvent::new(1000, 2.0, "param")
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

    /// Whether `s` is a `type`: a JSON type's name or a list of them.
    fn is_type(s: Option<&serde_json::Value>) -> bool {
        match s {
            Some(serde_json::Value::String(_)) => true,
            Some(serde_json::Value::Array(list)) => {
                !list.is_empty() && list.iter().all(serde_json::Value::is_string)
            }
            _ => false,
        }
    }

    /// The JSON paths (JSON Pointer) under `node` (at `path` in `root`) of
    /// every property and array item that has no `type`: through
    /// `properties`, `items`, `additionalProperties`, `$defs` and
    /// `definitions`, `anyOf`/`oneOf`/`allOf` members and `$ref` targets.
    fn untyped(
        root: &serde_json::Value,
        node: &serde_json::Value,
        path: &str,
        refs_seen: &mut Vec<String>,
        out: &mut Vec<String>,
    ) {
        use serde_json::Value;
        let Value::Object(map) = node else {
            return;
        };
        if let Some(Value::String(r)) = map.get("$ref")
            && !refs_seen.contains(r)
        {
            refs_seen.push(r.clone());
            match r.strip_prefix('#').and_then(|p| root.pointer(p)) {
                Some(target) => untyped(root, target, r, refs_seen, out),
                None => out.push(format!("{path}: $ref {r} resolves to nothing")),
            }
        }
        if let Some(Value::Object(props)) = map.get("properties") {
            for (name, p) in props {
                let at = format!("{path}/properties/{name}");
                if !is_type(p.get("type")) {
                    out.push(at.clone());
                }
                untyped(root, p, &at, refs_seen, out);
            }
        }
        match map.get("items") {
            Some(item @ Value::Object(_)) => {
                let at = format!("{path}/items");
                if !is_type(item.get("type")) {
                    out.push(at.clone());
                }
                untyped(root, item, &at, refs_seen, out);
            }
            Some(Value::Bool(_)) => out.push(format!("{path}/items")),
            _ => {}
        }
        for key in ["$defs", "definitions"] {
            if let Some(Value::Object(defs)) = map.get(key) {
                for (name, d) in defs {
                    untyped(root, d, &format!("{path}/{key}/{name}"), refs_seen, out);
                }
            }
        }
        for key in ["anyOf", "oneOf", "allOf", "prefixItems"] {
            if let Some(Value::Array(members)) = map.get(key) {
                for (i, m) in members.iter().enumerate() {
                    untyped(root, m, &format!("{path}/{key}/{i}"), refs_seen, out);
                }
            }
        }
        if let Some(extra @ Value::Object(_)) = map.get("additionalProperties") {
            untyped(
                root,
                extra,
                &format!("{path}/additionalProperties"),
                refs_seen,
                out,
            );
        }
    }

    fn untyped_in(schema: &serde_json::Value) -> Vec<String> {
        let mut out = Vec::new();
        untyped(schema, schema, "", &mut Vec::new(), &mut out);
        out
    }

    #[test]
    fn every_schema_property_has_a_type() {
        let mut missing = Vec::new();
        for c in channels() {
            let schema: serde_json::Value = serde_json::from_str(c.schema).expect(c.topic);
            missing.extend(
                untyped_in(&schema)
                    .into_iter()
                    .map(|path| format!("{} {}: {path}", c.topic, c.schema_name)),
            );
        }
        assert!(
            missing.is_empty(),
            "properties without a type: {missing:#?}"
        );
    }

    #[test]
    fn the_schema_walk_finds_every_untyped_property() {
        // Yesterday's `/events`: `from`/`to` were `serde_json::Value`, whose
        // schema is `true`; and the places the walk must reach.
        let schema = serde_json::json!({
            "type": "object",
            "properties": {
                "t": {"type": "number"},
                "from": true,
                "mode": {"enum": ["a", "b"]},
                "e": {"$ref": "#/$defs/E"},
                "list": {"type": "array", "items": {"$ref": "#/$defs/E"}},
                "either": {"type": ["object", "null"], "anyOf": [{"properties": {"x": {}}}]},
                "opt": {"type": ["number", "null"]}
            },
            "$defs": {"E": {"type": "object", "properties": {"to": {"description": "x"}}}}
        });
        let got = untyped_in(&schema);
        for path in [
            "/properties/from",
            "/properties/mode",
            "/properties/e",
            "/$defs/E/properties/to",
            "/properties/list/items",
            "/properties/either/anyOf/0/properties/x",
        ] {
            assert!(got.iter().any(|g| g.ends_with(path)), "{path} in {got:?}");
        }
        for typed in ["/properties/t", "/properties/opt"] {
            assert!(!got.iter().any(|g| g == typed), "{typed} in {got:?}");
        }
        // The generated `TrialEvent` schema, before and after the MCAP pass.
        let event = reply_schema_for::<TrialEvent>();
        assert!(untyped_in(&for_mcap(event)).is_empty());
    }

    /// What Lichtblick's `parseJsonSchema` (`@lichtblick/mcap-support`)
    /// refuses, in which case it drops the channel: a property whose `type`
    /// is not one of boolean, string, number, integer, object, array (a
    /// list of types included), a `oneOf` of anything but number
    /// constants, an object without `properties`, an array item likewise.
    fn lichtblick_refuses(schema: &serde_json::Value, path: &str, out: &mut Vec<String>) {
        use serde_json::Value;
        if schema.get("type") != Some(&Value::from("object")) {
            out.push(format!("{path}: not \"type\": \"object\""));
            return;
        }
        let Some(Value::Object(props)) = schema.get("properties") else {
            out.push(format!("{path}: an object without properties"));
            return;
        };
        for (name, p) in props {
            let at = format!("{path}.{name}");
            if let Some(alts) = p.get("oneOf") {
                let numbers = alts.as_array().is_some_and(|a| {
                    a.iter()
                        .all(|x| x.get("const").is_some_and(Value::is_number))
                });
                if !numbers {
                    out.push(format!("{at}: a oneOf not of number constants"));
                }
                continue;
            }
            match p.get("type").and_then(Value::as_str) {
                Some("boolean" | "string" | "number" | "integer") => {}
                Some("object") => lichtblick_refuses(p, &at, out),
                Some("array") => match p
                    .get("items")
                    .and_then(|i| i.get("type"))
                    .and_then(Value::as_str)
                {
                    Some("boolean" | "string" | "number" | "integer") => {}
                    Some("object") => lichtblick_refuses(&p["items"], &at, out),
                    other => out.push(format!("{at}: array items of type {other:?}")),
                },
                _ => out.push(format!("{at}: type {:?}", p.get("type"))),
            }
        }
    }

    #[test]
    fn every_schema_is_one_lichtblick_reads() {
        let mut refused = Vec::new();
        for c in channels() {
            let schema: serde_json::Value = serde_json::from_str(c.schema).expect(c.topic);
            lichtblick_refuses(&schema, c.topic, &mut refused);
            assert!(!c.schema.contains("$ref"), "{}: {}", c.topic, c.schema);
        }
        assert!(refused.is_empty(), "{refused:#?}");
        // The record's enums are plain string enums.
        let command: serde_json::Value = serde_json::from_str(channels()[0].schema).expect("json");
        assert_eq!(command["properties"]["control"]["type"], "string");
        assert_eq!(
            command["properties"]["control"]["enum"],
            serde_json::json!(["idle", "running", "estopped", "detached"])
        );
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
