//! The `[recordings]` and `[experiments]` tables of `tandem.toml`: where
//! live trials are recorded and how many threads run experiment batches.

use serde::Deserialize;

use super::{ConfigError, invalid};

pub use crate::recorder::DEFAULT_MAX_TRIAL_COMMANDS;

/// `[recordings]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordingsSection {
    /// Record every start … stop of the loop.
    pub enabled: bool,
    /// The directory (created if missing).
    pub dir: std::path::PathBuf,
    /// A recorder that cannot write stops the trial (`stop`) or lets it
    /// run on unrecorded (`continue`).
    pub on_failure: crate::recorder::OnFailure,
    /// A start is refused while the free space holds less trial than this
    /// at the measured byte rate (min).
    pub min_free_minutes: f64,
    /// Most commands (parameter changes, requests) a trial file lists;
    /// more are counted, not listed (the MCAP's `/events` and
    /// `NAME.events.jsonl`, written once each, still hold every change).
    pub max_trial_commands: usize,
}

impl Default for RecordingsSection {
    fn default() -> Self {
        Self {
            enabled: true,
            dir: "recordings".into(),
            on_failure: crate::recorder::OnFailure::Stop,
            min_free_minutes: 10.0,
            max_trial_commands: DEFAULT_MAX_TRIAL_COMMANDS,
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

impl RecordingsSection {
    /// The free-space rule's minutes, checked.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] outside 0..=1440.
    pub fn min_free_minutes(&self) -> Result<f64, ConfigError> {
        let m = self.min_free_minutes;
        if m.is_finite() && (0.0..=1440.0).contains(&m) {
            Ok(m)
        } else {
            Err(invalid(
                "recordings.min_free_minutes",
                "must be within 0..=1440 minutes",
            ))
        }
    }

    /// The trial file's command bound, checked.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] outside 16..=1000000.
    pub fn max_trial_commands(&self) -> Result<usize, ConfigError> {
        if (16..=1_000_000).contains(&self.max_trial_commands) {
            Ok(self.max_trial_commands)
        } else {
            Err(invalid(
                "recordings.max_trial_commands",
                "must be within 16..=1000000",
            ))
        }
    }

    /// Where trials are recorded; `None` when recording is off.
    #[must_use]
    pub fn dir(&self) -> Option<std::path::PathBuf> {
        self.enabled.then(|| self.dir.clone())
    }
}

impl ExperimentsSection {
    /// The worker threads: 0 becomes one per CPU.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] for more than 64.
    pub fn validate(&self) -> Result<usize, ConfigError> {
        match self.workers {
            0 => Ok(std::thread::available_parallelism().map_or(1, std::num::NonZero::get)),
            n if n <= 64 => Ok(n),
            _ => Err(invalid("experiments.workers", "must be within 0..=64")),
        }
    }
}
