//! The `[recordings]` and `[experiments]` tables of `tandem.toml`: where
//! live trials are recorded and how many threads run experiment batches.

use serde::Deserialize;

/// `[recordings]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordingsSection {
    /// Record every start … stop of the loop.
    pub enabled: bool,
    /// The directory (created if missing).
    pub dir: std::path::PathBuf,
}

impl Default for RecordingsSection {
    fn default() -> Self {
        Self {
            enabled: true,
            dir: "recordings".into(),
        }
    }
}

/// `[experiments]`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExperimentsSection {
    /// Worker threads for batch runs; 0 means one per CPU (the control
    /// thread, real-time, preempts them).
    pub workers: usize,
}
