//! The channels Tandem publishes, defined once for the MCAP recordings and
//! the Foxglove WebSocket: each a topic, a schema name, a JSON
//! Schema generated from its message type (in the subset every MCAP tool
//! reads, [`plain_schema`]) and JSON messages.
//!
//! - The signal channels ([`signals`]): `/control/command`,
//!   `/sensor/chambers`, `/barrier`, `/pose`, `/links`, one message each
//!   per tick (500 Hz), and `/events` (the trial events).
//! - Foxglove's well-known types ([`well_known`]), so the 3D and Log
//!   panels draw without a layout of their own: `/tf`
//!   (`foxglove.FrameTransform`), `/scene` (`foxglove.SceneUpdate`, built
//!   by [`scene::SceneEncoder`]) and `/log` (`foxglove.Log`, the events as
//!   log lines).

pub mod plain_schema;
pub mod scene;
pub mod signals;
pub mod well_known;

use std::sync::OnceLock;

use crate::protocol::reply_schema_for;
use crate::protocol::schemars::JsonSchema;
use crate::trial::recording::TrialEvent;

/// A channel: topic, schema name and its JSON Schema text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelDef {
    /// The topic.
    pub topic: &'static str,
    /// The schema's name (Foxglove's own for the well-known types).
    pub schema_name: &'static str,
    /// JSON Schema text, generated from the message type.
    pub schema: &'static str,
}

/// Index of `/events` in [`channels`].
pub const EVENTS: usize = 5;
/// Index of `/tf`.
pub const TF: usize = 6;
/// Index of `/scene`.
pub const SCENE: usize = 7;
/// Index of `/log`.
pub const LOG: usize = 8;
/// How many channels there are.
pub const COUNT: usize = 9;

/// The JSON Schema text of a message type, in the subset every MCAP tool
/// reads.
fn schema_text<T: JsonSchema>() -> String {
    plain_schema::for_mcap(reply_schema_for::<T>()).to_string()
}

/// Every channel, in a fixed order: the five record channels (in
/// [`signals::encode_record`]'s order), `/events`, `/tf`, `/scene`, `/log`.
/// The schemas are built once.
pub fn channels() -> [ChannelDef; COUNT] {
    static SCHEMAS: OnceLock<[String; COUNT]> = OnceLock::new();
    let s = SCHEMAS.get_or_init(|| {
        [
            schema_text::<signals::Command>(),
            schema_text::<signals::Chambers>(),
            schema_text::<signals::Barrier>(),
            schema_text::<signals::Pose>(),
            schema_text::<signals::Links>(),
            schema_text::<TrialEvent>(),
            schema_text::<well_known::FrameTransform>(),
            schema_text::<well_known::SceneUpdate>(),
            schema_text::<well_known::Log>(),
        ]
    });
    let def = |topic, schema_name, k: usize| ChannelDef {
        topic,
        schema_name,
        schema: &s[k],
    };
    [
        def(signals::RECORD_TOPICS[0], "tandem.Command", 0),
        def(signals::RECORD_TOPICS[1], "tandem.Chambers", 1),
        def(signals::RECORD_TOPICS[2], "tandem.Barrier", 2),
        def(signals::RECORD_TOPICS[3], "tandem.Pose", 3),
        def(signals::RECORD_TOPICS[4], "tandem.Links", 4),
        def("/events", "tandem.Event", EVENTS),
        def("/tf", "foxglove.FrameTransform", TF),
        def("/scene", "foxglove.SceneUpdate", SCENE),
        def("/log", "foxglove.Log", LOG),
    ]
}

/// The JSON of an event on `/events`.
#[must_use]
pub fn encode_event(e: &TrialEvent) -> Vec<u8> {
    serde_json::to_vec(e).unwrap_or_default()
}

/// An event as a `foxglove.Log` line stamped `stamp_ns` (Unix ns):
/// e-stops, faults and the detachment as warnings, the rest as info.
#[must_use]
pub fn log_of_event(e: &TrialEvent, stamp_ns: u64) -> well_known::Log {
    let level = match e.kind.as_str() {
        "estop" | "detached" => 4,
        "fault" => 3,
        _ => 2,
    };
    let mut message = e.kind.clone();
    if !e.field.is_empty() {
        message = format!("{message} {}", e.field);
    }
    if !e.from.is_empty() || !e.to.is_empty() {
        message = format!("{message}: {} → {}", e.from, e.to);
    }
    well_known::Log {
        timestamp: well_known::Time::from_ns(stamp_ns),
        level,
        message: format!("t={:.3} s {message}", e.t),
        name: format!("tandem/{}", e.kind),
        file: "",
        line: 0,
    }
}

/// The JSON of an event's log line.
#[must_use]
pub fn encode_log(e: &TrialEvent, stamp_ns: u64) -> Vec<u8> {
    serde_json::to_vec(&log_of_event(e, stamp_ns)).unwrap_or_default()
}

#[cfg(test)]
mod layout_tests;
#[cfg(test)]
mod tests;
