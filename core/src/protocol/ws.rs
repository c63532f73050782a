//! `GET /ws/telemetry`: a `hello`, then `telemetry` batches of consecutive
//! tick records, and `lagged` when the client fell behind and lost
//! messages. Every message is one JSON text frame tagged by `type`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::state::Backend;
pub use crate::params::Params;
pub use crate::telemetry::{MAX_TICKS_PER_MESSAGE, SCHEMA_VERSION, TelemetryRecord};

/// One message of the telemetry WebSocket.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// Sent once after the socket opens.
    Hello(Hello),
    /// Consecutive tick records.
    Telemetry(TelemetryBatch),
    /// This client lost messages (the server never waits for it).
    Lagged(Lagged),
}

impl ServerMessage {
    /// Parses one text frame; `None` for what is not one of the messages
    /// (a client skips it: a later server may send more kinds).
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        serde_json::from_str(text).ok()
    }
}

/// The first message: what the server runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Hello {
    /// Message schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// The backend.
    pub backend: Backend,
    /// Control period (s).
    pub period_s: f64,
    /// Most records in one `telemetry` message.
    pub max_ticks_per_message: usize,
    /// Every n-th tick is sent (the `rate` asked for; 1: every tick).
    pub decimate_every: u64,
    /// The parameters in force.
    pub params: Params,
}

/// Consecutive tick records, oldest first.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TelemetryBatch {
    /// The records.
    pub records: Vec<TelemetryRecord>,
}

/// Messages this client lost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Lagged {
    /// Lost just now.
    pub lost_messages: u64,
    /// Lost since the socket opened.
    pub lost_messages_total: u64,
}
