//! Telemetry out of the control thread: the pump that drains the ring into
//! batched, pre-serialised messages on a bounded broadcast channel, the
//! status board the API reads the loop's latest state from, and the
//! WebSocket clients' slots (bounded, stalled clients evicted).

mod clients;
mod foxglove_stats;
mod pump;
mod ros2_stats;
mod status;

pub use clients::{ClientRegistry, ClientSlot, Eviction, Full, STALLED_FOR_ADMISSION};
pub use foxglove_stats::FoxgloveStats;
pub use pump::{PumpConfig, TelemetryBatch, spawn_pump};
pub use ros2_stats::Ros2Stats;
pub use status::StatusBoard;
