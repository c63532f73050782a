//! `[telemetry]`: the pump's flush period, the loop → pump ring and the
//! WebSocket clients' limits (docs/server.md, "Telemetry").

use serde::Deserialize;

use super::control::ControlSection;
use super::{ConfigError, invalid};

/// `[telemetry]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TelemetrySection {
    /// The pump flushes every this many ms (1–20).
    pub flush_ms: u64,
    /// Ring between the loop and the pump (ticks).
    pub ring_ticks: usize,
    /// Messages a client may fall behind before it loses the oldest.
    pub client_backlog_messages: usize,
    /// Most WebSocket clients at once.
    pub max_clients: usize,
    /// A client one send to which waits this long (ms) is evicted.
    pub evict_after_ms: u64,
    /// SCHED_FIFO priority of the pump and the request workers (0:
    /// normal); never the streaming workers, which would take the CPU the
    /// e-stop's path needs.
    pub fanout_priority: u8,
}

impl Default for TelemetrySection {
    fn default() -> Self {
        Self {
            fanout_priority: 0,
            flush_ms: 2,
            ring_ticks: 16_384,
            client_backlog_messages: 1024,
            max_clients: 256,
            evict_after_ms: 2000,
        }
    }
}

/// Validated telemetry settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TelemetryConfig {
    /// Flush period (ns).
    pub flush_ns: u64,
    /// Ring length (ticks).
    pub ring_ticks: usize,
    /// Per-client backlog (messages).
    pub client_backlog_messages: usize,
    /// Client limit.
    pub max_clients: usize,
    /// A client one send to which waits this long (ms) is evicted.
    pub evict_after_ms: u64,
    /// SCHED_FIFO priority of the pump and async workers (0: normal).
    pub fanout_priority: u8,
}

impl TelemetrySection {
    /// Checks every rule of `[telemetry]`; the fan-out priority is checked
    /// against `[control]`'s (the pump must never preempt the loop).
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `telemetry.` key.
    pub fn validate(&self, control: &ControlSection) -> Result<TelemetryConfig, ConfigError> {
        if !(1..=20).contains(&self.flush_ms) {
            return Err(invalid("telemetry.flush_ms", "must be within 1..=20"));
        }
        if !(64..=1_048_576).contains(&self.ring_ticks) {
            return Err(invalid(
                "telemetry.ring_ticks",
                "must be within 64..=1048576",
            ));
        }
        if !(1..=65_536).contains(&self.client_backlog_messages) {
            return Err(invalid(
                "telemetry.client_backlog_messages",
                "must be within 1..=65536",
            ));
        }
        if self.fanout_priority > 0 && self.fanout_priority >= control.realtime_priority {
            return Err(invalid(
                "telemetry.fanout_priority",
                "must be 0, or below control.realtime_priority",
            ));
        }
        if !(1..=10_000).contains(&self.max_clients) {
            return Err(invalid("telemetry.max_clients", "must be within 1..=10000"));
        }
        if !(100..=60_000).contains(&self.evict_after_ms) {
            return Err(invalid(
                "telemetry.evict_after_ms",
                "must be within 100..=60000",
            ));
        }
        Ok(TelemetryConfig {
            flush_ns: self.flush_ms * 1_000_000,
            ring_ticks: self.ring_ticks,
            client_backlog_messages: self.client_backlog_messages,
            max_clients: self.max_clients,
            evict_after_ms: self.evict_after_ms,
            fanout_priority: self.fanout_priority,
        })
    }
}
