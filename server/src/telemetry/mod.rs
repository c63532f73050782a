//! Telemetry out of the control thread: the pump that drains the ring into
//! batched, pre-serialised messages on a bounded broadcast channel, and the
//! status board the API reads the loop's latest state from.

mod pump;
mod status;

pub use pump::{PumpConfig, TelemetryBatch, spawn_pump};
pub use status::StatusBoard;
