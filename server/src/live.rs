//! What the loop shows, for every door that reads it: the latest record
//! and applied parameters, the telemetry stream, the loop's period, the
//! workers long-lived streams run on, and the origins a browser may come
//! from. Reading only: every write goes through [`crate::operator`].

use std::sync::Arc;

use tokio::sync::broadcast;

use crate::backend::BackendKind;
use crate::streaming::StreamingRuntime;
use crate::telemetry::{StatusBoard, TelemetryBatch};

/// The loop as the doors see it; shared as `Arc<Live>`.
#[derive(Debug)]
pub struct Live {
    /// Which backend runs.
    pub backend: BackendKind,
    /// Latest record, statistics and applied parameters.
    pub board: Arc<StatusBoard>,
    /// Subscribe here for telemetry (weak: the pump's drop ends the stream).
    pub telemetry: broadcast::WeakSender<Arc<TelemetryBatch>>,
    /// The loop period (s).
    pub period_s: f64,
    /// The workers every long-lived stream runs on, apart from the
    /// workers that answer requests (see [`crate::streaming`]).
    pub streaming: Arc<StreamingRuntime>,
    /// `[server] allowed_origins`, normalised: browsers from these origins
    /// are accepted besides the same origin.
    pub allowed_origins: Vec<String>,
}
