//! The messages of `/ws/telemetry` as the dashboard reads them. The tick
//! record is tandem-core's own [`TelemetryRecord`] (the server writes it
//! with the same type); the envelopes are the server's: a `hello` first,
//! then `telemetry` batches of consecutive records, and `lagged` when this
//! client fell behind and lost messages. Unknown message types are skipped.

use serde::Deserialize;
use tandem_core::params::Params;
pub use tandem_core::telemetry::TelemetryRecord as TickRecord;

/// One message of the telemetry WebSocket.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// Sent once after the socket opens.
    Hello(Hello),
    /// Consecutive tick records.
    Telemetry(Batch),
    /// This client lost messages (the server never waits for it).
    Lagged(Lagged),
    /// Anything else: ignored.
    #[serde(other)]
    Other,
}

/// The first message: what the server runs.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct Hello {
    /// Message schema version.
    pub schema_version: u32,
    /// Backend name ("sim", "go1").
    pub backend: String,
    /// Control period (s).
    pub period_s: f64,
    /// The parameters in force.
    pub params: Option<Params>,
}

/// Consecutive tick records.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct Batch {
    /// The records, oldest first.
    pub records: Vec<TickRecord>,
}

/// Messages this client lost.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(default)]
pub struct Lagged {
    /// Lost just now.
    pub lost_messages: u64,
    /// Lost since the socket opened.
    pub lost_messages_total: u64,
}

/// Parses one text frame; `None` for what is not JSON of a known shape.
#[must_use]
pub fn parse(text: &str) -> Option<ServerMessage> {
    serde_json::from_str(text).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_servers_messages_parse() {
        let hello = parse(
            r#"{"type":"hello","schema_version":1,"backend":"sim","period_s":0.002,
               "max_ticks_per_message":10,"decimate_every":1}"#,
        );
        assert!(matches!(hello, Some(ServerMessage::Hello(h)) if h.backend == "sim"));
        let record = TickRecord {
            t: 0.5,
            f: [1.0, 2.0, 3.0, 4.0],
            f_v: -0.5,
            ..TickRecord::default()
        };
        let wire = serde_json::json!({"type": "telemetry", "records": [record]}).to_string();
        let Some(ServerMessage::Telemetry(b)) = parse(&wire) else {
            panic!("not a batch: {wire}")
        };
        assert_eq!(b.records, vec![record]);
        assert_eq!(
            parse(r#"{"type":"lagged","lost_messages":3,"lost_messages_total":5}"#),
            Some(ServerMessage::Lagged(Lagged {
                lost_messages: 3,
                lost_messages_total: 5
            }))
        );
        assert_eq!(parse(r#"{"type":"status"}"#), Some(ServerMessage::Other));
        assert_eq!(parse("not json"), None);
    }
}
