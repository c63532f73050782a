//! The channels' schemas against their messages and the MCAP tools' rules.

use super::plain_schema::for_mcap;
use super::scene::{SceneEncoder, SceneGeometry, SceneMessages};
use super::signals::{decode_into, encode_record};
use super::*;
use crate::control::ControlMode;
use crate::telemetry::TelemetryRecord;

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
    // A scene tick (seq a multiple of both rates) with a force to draw.
    let scene_tick = TelemetryRecord {
        seq: 500,
        u_h: [3.0, -4.0, 0.1],
        robot_pose: [1.0, 2.0, 0.5],
        ..r
    };
    let mut scene = SceneMessages::default();
    let due = SceneEncoder::new(SceneGeometry::default()).step(
        &scene_tick,
        1_700_000_000_123_456_789,
        &mut scene,
    );
    assert!(due.tf && due.scene, "{due:?}");
    let messages: Vec<(usize, Vec<u8>)> = out
        .iter()
        .cloned()
        .enumerate()
        .chain([
            (EVENTS, encode_event(&event)),
            (TF, scene.transforms[0].clone()),
            (TF, scene.transforms[1].clone()),
            (SCENE, scene.scene.clone()),
            (LOG, encode_log(&event, 1_700_000_000_000_000_000)),
        ])
        .collect();
    let all = channels();
    for k in 0..COUNT {
        assert!(
            messages.iter().any(|(i, _)| *i == k),
            "channel {k} not checked"
        );
    }
    for (k, bytes) in messages {
        let c = all[k];
        let schema: serde_json::Value = serde_json::from_str(c.schema).expect(c.topic);
        assert_eq!(schema["type"], "object", "{}", c.topic);
        if k <= EVENTS {
            assert!(schema["properties"]["t"].is_object(), "{}", c.topic);
        }
        let message: serde_json::Value = serde_json::from_slice(&bytes).expect("json");
        crate::protocol::conformance::check(&schema, &message)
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
        serde_json::json!(["idle", "running", "estopped", "detached", "manual"])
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

#[test]
fn record_messages_read_back_into_the_record() {
    let r = TelemetryRecord {
        t: 0.25,
        f: [1.0, -2.0, 3.0, 4.5],
        u_h: [0.5, 0.25, -0.125],
        v: [0.1, 0.2, 0.3],
        w: 0.75,
        f_v: -0.5,
        f_min: 2.5,
        detached: true,
        control: ControlMode::Detached,
        pose: [1.0, 2.0, 3.0],
        robot_pose: [4.0, 5.0, 6.0],
        sample_fresh: true,
        robot_velocity: [0.5, -0.25, 0.125],
        sample_age: Some(0.098),
        state_age: Some(0.001),
        ..TelemetryRecord::default()
    };
    let mut out: [Vec<u8>; 5] = Default::default();
    encode_record(&r, r.t, &mut out);
    let mut back = TelemetryRecord::default();
    for (topic, bytes) in signals::RECORD_TOPICS.iter().zip(&out) {
        assert!(decode_into(&mut back, topic, bytes), "{topic}");
    }
    let fields = |x: &TelemetryRecord| {
        (
            x.t,
            x.f,
            x.u_h,
            x.v,
            x.w,
            x.f_v,
            x.f_min,
            x.detached,
            x.control,
            x.pose,
            x.robot_pose,
            x.sample_fresh,
        )
    };
    assert_eq!(fields(&back), fields(&r));
    let measured = |x: &TelemetryRecord| (x.robot_velocity, x.sample_age, x.state_age);
    assert_eq!(measured(&back), measured(&r));
    assert!(!decode_into(&mut back, "/nope", &out[0]));
    assert!(
        !decode_into(&mut back, "/barrier", b"{\"t\": 1}"),
        "a message missing fields"
    );
    // A barrier message of a recording before f_min was written still reads.
    let old = br#"{"t":1.0,"f_m":1.0,"W":0.0,"dW_dfm":0.0,"F_v":0.0,"barrier_violated":false,"detached":false}"#;
    assert!(decode_into(&mut back, "/barrier", old));
    assert_eq!(back.f_min, 0.0);
}

#[test]
fn the_scene_follows_the_robot_and_keeps_a_bounded_path() {
    let mut enc = SceneEncoder::new(SceneGeometry { lever_m: 0.8 });
    let mut last = serde_json::Value::Null;
    let mut tf_ticks = 0;
    for seq in 0..(scene::SCENE_EVERY * (scene::PATH_POINTS as u64 + 5)) {
        let r = TelemetryRecord {
            seq,
            robot_pose: [seq as f64 * 1e-3, 0.0, std::f64::consts::FRAC_PI_2],
            u_h: [0.0, 10.0, 0.0],
            ..TelemetryRecord::default()
        };
        let mut m = SceneMessages::default();
        let due = enc.step(&r, seq * 2_000_000, &mut m);
        assert_eq!(due.tf, seq % scene::TF_EVERY == 0);
        assert_eq!(due.scene, seq % scene::SCENE_EVERY == 0);
        if seq == 0 {
            // The first tick of a second encoder, off the grid of either.
            let mut late = SceneEncoder::new(SceneGeometry::default());
            let off = TelemetryRecord { seq: 7, ..r };
            let first = late.step(&off, 0, &mut SceneMessages::default());
            assert!(first.tf && first.scene, "an encoder's first tick has both");
            let second = late.step(
                &TelemetryRecord { seq: 8, ..r },
                0,
                &mut SceneMessages::default(),
            );
            assert!(!second.tf && !second.scene);
        }
        assert_eq!(m.scene.is_empty(), !due.scene);
        if due.tf {
            tf_ticks += 1;
            let tf: serde_json::Value = serde_json::from_slice(&m.transforms[0]).expect("tf");
            assert_eq!(tf["child_frame_id"], "base_link");
            assert_eq!(tf["translation"]["x"], r.robot_pose[0]);
            // A quarter turn about z.
            let z = tf["rotation"]["z"].as_f64().expect("z");
            assert!((z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12, "{z}");
            let ns = tf["timestamp"]["sec"].as_u64().expect("sec") * 1_000_000_000
                + tf["timestamp"]["nsec"].as_u64().expect("nsec");
            assert_eq!(ns, seq * 2_000_000);
        }
        if due.scene {
            last = serde_json::from_slice(&m.scene).expect("scene");
        }
    }
    assert!(tf_ticks > 0);
    let entities = last["entities"].as_array().expect("entities");
    let by_id = |id: &str| entities.iter().find(|e| e["id"] == id).expect(id);
    let path = by_id("path")["lines"][0]["points"]
        .as_array()
        .expect("points");
    assert_eq!(path.len(), scene::PATH_POINTS, "bounded");
    // The hand at the far end of the 0.8 m object, the force along +y of
    // the cup at 10 N × 0.02 m/N.
    assert_eq!(by_id("hand")["spheres"][0]["pose"]["position"]["x"], 0.8);
    let arrow = &by_id("force")["arrows"][0];
    let length = arrow["shaft_length"].as_f64().expect("shaft")
        + arrow["head_length"].as_f64().expect("head");
    assert!((length - 0.2).abs() < 1e-12, "{length}");
    assert!(
        (arrow["pose"]["orientation"]["z"].as_f64().expect("z") - std::f64::consts::FRAC_1_SQRT_2)
            .abs()
            < 1e-12
    );
}

#[test]
fn events_become_log_lines_with_their_level() {
    let estop = TrialEvent {
        field: "foxglove".into(),
        to: "3".into(),
        ..TrialEvent::new(10, 1.5, "estop")
    };
    let log = log_of_event(&estop, 2_500_000_000);
    assert_eq!(log.level, 4);
    assert_eq!((log.timestamp.sec, log.timestamp.nsec), (2, 500_000_000));
    assert!(
        log.message.contains("estop foxglove") && log.message.contains("3"),
        "{}",
        log.message
    );
    let param = TrialEvent {
        field: "k1".into(),
        from: "10".into(),
        to: "12".into(),
        ..TrialEvent::new(1, 0.0, "param")
    };
    assert_eq!(log_of_event(&param, 0).level, 2);
}
