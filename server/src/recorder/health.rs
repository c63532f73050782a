//! Whether the recorder can write: a recorder that cannot is a fault, not
//! a log line. A full disk once lost a trial silently while the robot ran
//! on and the next start was accepted onto four empty files. Now the first
//! failure is latched here with its reason; with `[recordings] on_failure =
//! "stop"` (the default) it stops the trial as the operator's stop does
//! (ramped, through the loop's inbox, so it is an applied command like any
//! other); a start is refused while it holds, and while the free space
//! would not hold `min_free_minutes` of trial at the measured rate.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};

/// What a failed recorder does to the trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnFailure {
    /// Stop the trial (ramped): nothing runs unrecorded.
    #[default]
    Stop,
    /// Run on unrecorded, the failure shown (a lab's choice).
    Continue,
}

/// Before a trial has been measured: what a trial writes per second (CSV
/// and MCAP at 500 Hz: 0.72 MB/s measured on a sim trial, 620 kB in
/// 0.86 s), rounded up. After each trial its own rate is used.
pub const DEFAULT_BYTES_PER_S: u64 = 750_000;

/// The recorder's health, shared by the recorder thread and the API.
pub struct RecorderHealth {
    failed: AtomicBool,
    reason: Mutex<Option<String>>,
    failures: AtomicU64,
    bytes_per_s: AtomicU64,
    on_failure: OnFailure,
    stop: OnceLock<Box<dyn Fn() + Send + Sync>>,
}

impl std::fmt::Debug for RecorderHealth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecorderHealth")
            .field("failed", &self.failed.load(Ordering::Relaxed))
            .field("on_failure", &self.on_failure)
            .finish_non_exhaustive()
    }
}

impl RecorderHealth {
    /// A healthy recorder that reacts to a failure by `on_failure`.
    #[must_use]
    pub fn new(on_failure: OnFailure) -> Self {
        Self {
            failed: AtomicBool::new(false),
            reason: Mutex::new(None),
            failures: AtomicU64::new(0),
            bytes_per_s: AtomicU64::new(DEFAULT_BYTES_PER_S),
            on_failure,
            stop: OnceLock::new(),
        }
    }

    /// How a failure stops the trial (the server wires the loop's inbox).
    pub fn set_stop(&self, stop: Box<dyn Fn() + Send + Sync>) {
        let _ = self.stop.set(stop);
    }

    /// A write failed: latched with its reason; the first failure stops the
    /// trial where `on_failure` says so.
    pub fn fail(&self, reason: &str) {
        self.failures.fetch_add(1, Ordering::Relaxed);
        if self.failed.swap(true, Ordering::AcqRel) {
            return;
        }
        *self.reason.lock().unwrap_or_else(PoisonError::into_inner) = Some(reason.to_owned());
        if self.on_failure == OnFailure::Stop {
            tracing::error!("recording failed, stopping the trial: {reason}");
            if let Some(stop) = self.stop.get() {
                stop();
            }
        } else {
            tracing::error!("recording failed, running on unrecorded: {reason}");
        }
    }

    /// Whether the recorder cannot write now (one atomic load: the
    /// control thread asks every tick).
    #[must_use]
    pub fn is_failed(&self) -> bool {
        self.failed.load(Ordering::Acquire)
    }

    /// Why the recorder cannot write, while it cannot.
    #[must_use]
    pub fn failure(&self) -> Option<String> {
        if !self.failed.load(Ordering::Acquire) {
            return None;
        }
        self.reason
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Write failures since start.
    #[must_use]
    pub fn failures(&self) -> u64 {
        self.failures.load(Ordering::Relaxed)
    }

    /// A finished trial's measured rate (bytes of its files per second).
    pub fn measured(&self, bytes: u64, seconds: f64) {
        if seconds >= 1.0 && bytes > 0 {
            let rate = (bytes as f64 / seconds) as u64;
            self.bytes_per_s.store(rate.max(1), Ordering::Relaxed);
        }
    }

    /// Whether a trial may start recording into `dir`: a latched failure
    /// is cleared only by a write that succeeds now (the operator freed
    /// space or fixed the directory), and the free space must hold
    /// `min_free_minutes` at the measured rate.
    ///
    /// # Errors
    /// The rule broken, in words, with the figures.
    pub fn admit_start(&self, dir: &Path, min_free_minutes: f64) -> Result<(), String> {
        if let Some(reason) = self.failure() {
            probe(dir).map_err(|e| {
                format!("the recorder cannot write ({reason}); a test write fails too: {e}")
            })?;
            self.failed.store(false, Ordering::Release);
        }
        let stat = nix::sys::statvfs::statvfs(dir)
            .map_err(|e| format!("the recordings directory cannot be read: {e}"))?;
        let free = stat.blocks_available().saturating_mul(stat.fragment_size());
        let rate = self.bytes_per_s.load(Ordering::Relaxed);
        let need = (min_free_minutes * 60.0 * rate as f64) as u64;
        if free < need {
            return Err(format!(
                "{free} bytes free in the recordings directory, less than recordings.min_free_minutes \
                 ({min_free_minutes} min) of trial at {rate} bytes/s needs ({need})"
            ));
        }
        Ok(())
    }
}

/// A small write, synced and removed: whether the directory takes data.
fn probe(dir: &Path) -> std::io::Result<()> {
    use std::io::Write;
    let path = dir.join(".tandem-write-probe");
    let result = std::fs::File::create(&path).and_then(|mut f| {
        f.write_all(&[0u8; 64 * 1024])?;
        f.sync_all()
    });
    let _ = std::fs::remove_file(&path);
    result
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;

    #[test]
    fn the_first_failure_stops_once_and_a_good_write_clears_it() {
        let stops = Arc::new(AtomicU64::new(0));
        let health = RecorderHealth::new(OnFailure::Stop);
        let counted = stops.clone();
        health.set_stop(Box::new(move || {
            counted.fetch_add(1, Ordering::Relaxed);
        }));
        assert_eq!(health.failure(), None);
        health.fail("recording t: No space left on device");
        health.fail("recording t: No space left on device");
        assert_eq!(stops.load(Ordering::Relaxed), 1, "one stop per failure");
        assert_eq!(health.failures(), 2);
        assert!(health.failure().is_some_and(|r| r.contains("No space")));
        let dir = std::env::temp_dir();
        // The directory writes again: the start clears the failure.
        assert_eq!(health.admit_start(&dir, 0.0), Ok(()));
        assert_eq!(health.failure(), None);
        // A directory that is gone refuses, naming why.
        health.fail("gone");
        let missing = dir.join(format!("tandem-missing-{}", std::process::id()));
        let e = health.admit_start(&missing, 0.0).expect_err("refused");
        assert!(e.contains("cannot write") && e.contains("gone"), "{e}");
    }

    #[test]
    fn continue_runs_on_and_free_space_is_judged_at_the_measured_rate() {
        let health = RecorderHealth::new(OnFailure::Continue);
        health.set_stop(Box::new(|| panic!("continue never stops")));
        health.fail("full");
        assert!(health.failure().is_some());
        let dir = std::env::temp_dir();
        health.measured(u64::MAX / 2, 1.0);
        let e = health
            .admit_start(&dir, 10.0)
            .expect_err("no disk holds that");
        assert!(e.contains("min_free_minutes"), "{e}");
    }
}
