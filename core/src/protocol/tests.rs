//! The contract's own tests: every wire type has a schema, a value of the
//! type conforms to it, and a field the type does not declare fails it.

use serde::Serialize;
use serde_json::{Value, json};

use super::conformance::check;
use super::control::{ControlReply, EstopPress, EstopSource};
use super::experiments::{BatchReport, BatchStatus, RunErrorBody};
use super::recordings::RecordingList;
use super::sim::{HandRequest, Person, ScenarioRequest, SimReply};
use super::state::{
    Backend, ConnectionReport, EstopState, Links, LoopReply, RealtimeReport, StateReply,
    TelemetryReply,
};
use super::ws::{Hello, Lagged, ServerMessage, TelemetryBatch};
use super::{reply_schema_for, schema_for};
use crate::control::ControlMode;
use crate::params::Params;
use crate::telemetry::TelemetryRecord;

fn conforms<T: Serialize + schemars::JsonSchema>(value: &T) -> Value {
    let schema = reply_schema_for::<T>();
    let json = serde_json::to_value(value).expect("serialises");
    check(&schema, &json).unwrap_or_else(|e| panic!("{e}\n{json}\n{schema:#}"));
    json
}

pub(super) fn sample_state() -> StateReply {
    StateReply {
        backend: Backend::Sim,
        control: ControlMode::Estopped,
        bap: true,
        damping_mode: Params::default().damping_mode,
        params: Params::default(),
        detached: false,
        shadow: false,
        estop: Some(EstopState {
            seq: 2,
            source: EstopSource::Dashboard,
            latched: true,
        }),
        automation: Default::default(),
        recording_failed: None,
        t: 1.5,
        links: Links::default(),
        hardware: None,
        loop_stats: LoopReply {
            period_us: 2000.0,
            stats: crate::loop_stats::LoopStatsSnapshot::default(),
            realtime: RealtimeReport::default(),
        },
        telemetry: TelemetryReply::default(),
        connections: ConnectionReport::default(),
        sim: Some(super::state::SimReport {
            person: super::state::SimPerson::Scripted,
            scenario: crate::sim::ScenarioKind::Arc,
            distance_m: 1.0,
            angle_deg: 90.0,
            start_delay_s: 1.0,
            move_time_s: 3.0,
            script_s: None,
            hand_held: false,
        }),
        drive: super::drive::DriveReport::default(),
        foxglove: Some(super::state::FoxgloveReply {
            listen: "127.0.0.1:8765".into(),
            control: false,
            clients: 2,
            lost_messages: 0,
            evicted: 0,
        }),
        lag: crate::control::LagReport {
            measured_s: Some(0.31),
            tau_hat_s: 0.1,
            tolerance_s: 0.025,
            warning: Some(crate::control::LagWarning::TauHatTooShort),
            axes: [crate::protocol::state::LagAxis {
                segments: 12,
                status: crate::protocol::state::LagStatus::Measured,
                lag_s: Some(0.31),
            }; 3],
        },
        ros2: Some(super::state::Ros2Reply {
            domain: 42,
            namespace: "/lab/dog_1".into(),
            control: true,
            written: 1200,
            failed: 0,
            lost_records: 3,
        }),
    }
}

#[test]
fn every_reply_conforms_to_its_own_schema() {
    let state = conforms(&sample_state());
    assert_eq!(state["lag"]["warning"], "tau_hat_too_short");
    assert_eq!(state["lag"]["axes"][2]["status"], "measured");
    // The documented shape (docs/server.md): flattened loop figures.
    assert!(state["loop"]["ticks"].is_u64() && state["loop"]["lateness"]["p99_us"].is_number());
    let record = TelemetryRecord {
        estop: Some(EstopPress {
            seq: 1,
            source: EstopSource::Rest,
        }),
        ..TelemetryRecord::default()
    };
    conforms(&ControlReply::from(&record));
    let shadow = conforms(&super::shadow::ShadowReply::from(&TelemetryRecord {
        shadow: true,
        ..record
    }));
    assert_eq!(shadow["shadow"], true);
    conforms(&SimReply {
        accepted: true,
        person: Person::Arc,
    });
    conforms(&RecordingList::default());
    conforms(&BatchReport {
        id: "b1".into(),
        status: BatchStatus::Running,
        done: 0,
        total: 2,
        results: vec![],
        errors: vec![],
        population: None,
    });
    conforms(&RunErrorBody {
        error: "run 0: invalid `k1`".into(),
        run: None,
        field: "k1".into(),
        rule: "must be finite".into(),
    });
    let hello = conforms(&ServerMessage::Hello(Hello::default()));
    assert_eq!(hello["type"], "hello");
    let measured = TelemetryRecord {
        robot_velocity: [0.25, 0.0, -0.5],
        sample_age: Some(0.05),
        state_age: Some(0.001),
        ..record
    };
    let batch = conforms(&ServerMessage::Telemetry(TelemetryBatch {
        records: vec![record, measured],
    }));
    assert_eq!(batch["type"], "telemetry");
    assert_eq!(batch["records"][0]["sample_age"], Value::Null);
    assert_eq!(batch["records"][1]["state_age"], 0.001);
    conforms(&ServerMessage::Lagged(Lagged {
        lost_messages: 1,
        lost_messages_total: 3,
    }));
}

#[test]
fn a_field_the_type_does_not_declare_fails() {
    let schema = reply_schema_for::<StateReply>();
    let mut state = serde_json::to_value(sample_state()).expect("serialises");
    // What the dashboard's old fake server sent and the server never did.
    state["loop"]["late_p99_us"] = json!(4.0);
    let e = check(&schema, &state).expect_err("an undeclared loop figure");
    assert_eq!(e.path, "$.loop.late_p99_us");
    let schema = reply_schema_for::<ServerMessage>();
    let hello = json!({"type": "hello", "schema_version": 1, "backend": "sim",
        "period_s": 0.002, "max_ticks_per_message": 10, "decimate_every": 1,
        "params": Params::default(), "extra": 1});
    check(&schema, &hello).expect_err("an undeclared hello field");
    let unknown = json!({"type": "status"});
    check(&schema, &unknown).expect_err("an unknown message type");
}

#[test]
fn request_bodies_read_what_their_schemas_allow() {
    let schema = schema_for::<HandRequest>();
    check(&schema, &json!({"fx": 1.0})).expect("missing keys are 0");
    check(&schema, &json!({"fz": 1.0})).expect_err("no such key");
    let schema = schema_for::<ScenarioRequest>();
    check(&schema, &json!({"scenario": "arc", "angle_deg": 90.0})).expect("flattened keys");
    check(&schema, &json!({"angle_deg": 90.0})).expect_err("the scenario is required");
    let parsed: ScenarioRequest =
        serde_json::from_value(json!({"scenario": "arc", "angle_deg": 90.0})).expect("parses");
    assert_eq!(parsed.keys.angle_deg, Some(90.0));
    let schema = schema_for::<super::shadow::ShadowBody>();
    check(&schema, &json!({"shadow": false})).expect("a boolean");
    for refused in [
        json!({}),
        json!({"shadow": 1}),
        json!({"shadow": true, "on": true}),
    ] {
        check(&schema, &refused).expect_err("shadow is a required boolean, alone");
    }
}

#[test]
fn the_wire_names_are_the_documented_ones() {
    // docs/server.md, tests/e2e and examples/*.py read these names.
    let state = serde_json::to_value(sample_state()).expect("serialises");
    let mut keys: Vec<&str> = state
        .as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "automation",
            "backend",
            "bap",
            "connections",
            "control",
            "damping_mode",
            "detached",
            "drive",
            "estop",
            "foxglove",
            "lag",
            "links",
            "loop",
            "params",
            "recording_failed",
            "ros2",
            "shadow",
            "sim",
            "t",
            "telemetry"
        ]
    );
    assert_eq!(
        state["estop"],
        json!({"seq": 2, "source": "dashboard", "latched": true})
    );
    let lagged = serde_json::to_value(ServerMessage::Lagged(Lagged {
        lost_messages: 1,
        lost_messages_total: 2,
    }))
    .expect("serialises");
    assert_eq!(
        lagged,
        json!({"type": "lagged", "lost_messages": 1, "lost_messages_total": 2})
    );
}

#[test]
#[ignore = "prints the schemas"]
fn print_schemas() {
    for s in [
        reply_schema_for::<StateReply>(),
        reply_schema_for::<ServerMessage>(),
        schema_for::<crate::params::ParamsPatch>(),
    ] {
        println!("{s:#}");
    }
}
