//! The ROS 2 participant's books, shared with `GET /api/state`: its
//! settings once it runs, and the writers' counters. Kept beside the
//! Foxglove port's books, where the REST door reads them without naming
//! the ROS 2 door.

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use tandem_core::protocol::state::Ros2Reply;

use crate::config::Ros2Config;

/// The participant's books.
#[derive(Debug, Default)]
pub struct Ros2Stats {
    /// The settings, once the participant runs.
    pub running: OnceLock<Ros2Config>,
    /// Samples written, every topic together.
    pub written: AtomicU64,
    /// Writes DDS refused.
    pub failed: AtomicU64,
    /// Records lost while the writers' thread lagged on the broadcast.
    pub lost_records: AtomicU64,
}

impl Ros2Stats {
    /// `GET /api/state`'s `ros2`; `None` while the participant is off.
    #[must_use]
    pub fn report(&self) -> Option<Ros2Reply> {
        let config = self.running.get()?;
        Some(Ros2Reply {
            domain: config.domain,
            namespace: config.namespace.clone(),
            control: config.control,
            written: self.written.load(Ordering::Relaxed),
            failed: self.failed.load(Ordering::Relaxed),
            lost_records: self.lost_records.load(Ordering::Relaxed),
        })
    }
}
