//! The messages of `/ws/telemetry` as the dashboard reads them.
//!
//! The server sends a `hello` message first, then batches of tick records
//! (one per 2 ms control tick, DESIGN §3 step 6). Parsing is lenient on
//! purpose: every field has a default and unknown fields are ignored, so a
//! server that adds a field does not break a dashboard that is already open.

use serde::Deserialize;

/// One message of the telemetry WebSocket.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum ServerMessage {
    /// Sent once after the socket opens.
    Hello(Hello),
    /// Consecutive tick records.
    Batch(Batch),
    /// Anything else: ignored.
    #[serde(other)]
    Other,
}

/// The first message: what the server runs.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct Hello {
    /// Telemetry protocol version.
    pub version: u32,
    /// Backend name ("sim", "robot", …).
    pub backend: String,
    /// Control period (s).
    pub dt: f64,
    /// Identifies one run of the server: a new value means it restarted.
    pub session: String,
}

/// Consecutive tick records, plus what was lost before them.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct Batch {
    /// The records, oldest first.
    pub ticks: Vec<TickRecord>,
    /// Records the server dropped for this client since the previous batch
    /// (a slow client is never waited for: its queue drops and counts).
    pub dropped: u64,
}

/// One control tick (DESIGN §3 step 6).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(default)]
pub struct TickRecord {
    /// Scheduled time t_k (s) on the 2 ms grid.
    pub t: f64,
    /// Commanded body velocity v_{k+1} = [v_x, v_y, ω] (m/s, m/s, rad/s).
    pub v: [f64; 3],
    /// Human wrench in the body frame u_h = [f_x, f_y, τ_z] (N, N, N·m).
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N).
    pub f: [f64; 4],
    /// Barrier margin f_m = h(f) − f_min (N).
    pub f_m: f64,
    /// Barrier potential W (J).
    #[serde(rename = "W")]
    pub w: f64,
    /// ∂W/∂f_m.
    #[serde(rename = "dW_dfm")]
    pub dw_dfm: f64,
    /// BAP torque F_v,z (N·m).
    #[serde(rename = "F_v")]
    pub f_v: f64,
    /// Damping factor ζ_k.
    pub zeta: f64,
    /// Power P_k = v·u_h (W).
    pub power: f64,
    /// Cumulative energy E (J).
    pub energy: f64,
    /// Robot pose [x, y, θ] in the world frame (m, m, rad).
    pub pose: [f64; 3],
    /// The object has come off the cup.
    pub detached: bool,
    /// f_m ≤ 0 this tick.
    pub barrier_violated: bool,
    /// Control state ("idle", "running", "estopped", …).
    pub control: Option<String>,
    /// Link health as the server reports it.
    pub link: Option<serde_json::Value>,
    /// The person's hand [x, y] in the world frame (sim only).
    pub hand: Option<[f64; 2]>,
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
    fn hello_and_batch_parse_with_defaults_and_extra_fields() {
        let hello = parse(r#"{"type":"hello","backend":"sim","dt":0.002,"future":1}"#);
        assert!(matches!(hello, Some(ServerMessage::Hello(h)) if h.backend == "sim"));
        let batch = parse(
            r#"{"type":"batch","dropped":3,"ticks":[{"t":0.5,"f":[1,2,3,4],"F_v":-0.5,
               "dW_dfm":2,"W":1,"control":"running","new_field":true}]}"#,
        );
        let Some(ServerMessage::Batch(b)) = batch else {
            panic!("not a batch: {batch:?}")
        };
        assert_eq!(b.dropped, 3);
        assert_eq!(
            b.ticks[0].f.map(f64::to_bits),
            [1.0, 2.0, 3.0, 4.0].map(f64::to_bits)
        );
        assert!((b.ticks[0].f_v + 0.5).abs() < 1e-12);
        assert_eq!(b.ticks[0].control.as_deref(), Some("running"));
        assert_eq!(
            parse(r#"{"type":"status"}"#),
            Some(ServerMessage::Other),
            "unknown message types are skipped, not errors"
        );
        assert_eq!(parse("not json"), None);
    }
}
