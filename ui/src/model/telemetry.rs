//! The messages of `/ws/telemetry` as the dashboard reads them: the
//! protocol's own types (`tandem_core::protocol::ws`), the very
//! ones the server writes — a `hello` first, then `telemetry` batches of
//! consecutive tick records, and `lagged` when this client fell behind and
//! lost messages. A frame that is none of them is skipped.

pub use tandem_core::protocol::ws::{Hello, Lagged, ServerMessage, TelemetryBatch as Batch};
pub use tandem_core::telemetry::TelemetryRecord as TickRecord;

/// Control period of the server (DESIGN §2), used until `hello` says.
pub const DEFAULT_DT_S: f64 = 0.002;

/// Parses one text frame; `None` for what is not one of the server's
/// messages (skipped: a later server may send more kinds).
#[must_use]
pub fn parse(text: &str) -> Option<ServerMessage> {
    ServerMessage::parse(text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::params::Params;
    use tandem_core::protocol::state::Backend;

    #[test]
    fn the_servers_messages_parse() {
        let hello = serde_json::json!({"type": "hello", "schema_version": 1, "backend": "sim",
            "period_s": 0.002, "max_ticks_per_message": 10, "decimate_every": 1,
            "params": Params::default()})
        .to_string();
        assert!(
            matches!(parse(&hello), Some(ServerMessage::Hello(h)) if h.backend == Backend::Sim)
        );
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
        assert_eq!(
            parse(r#"{"type":"status"}"#),
            None,
            "an unknown kind is skipped"
        );
        assert_eq!(parse("not json"), None);
    }
}
