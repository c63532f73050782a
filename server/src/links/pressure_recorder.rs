//! Live recording of raw MIGHTY pressures for the calibration fits
//! (`POST /api/calibration/record`): the serial reader thread appends every
//! good sample while a recording is on. The reader thread may lock here
//! (it is not the control thread); when no recording is on it only loads
//! one atomic.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};
use std::time::Instant;

use tandem_core::mighty::Pressures;
use thiserror::Error;

/// Most samples one recording keeps (~2.8 h at 10 Hz); later ones are
/// counted and dropped.
pub const MAX_RECORDED_SAMPLES: usize = 100_000;

/// A recording is already running.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("a calibration recording is already running")]
pub struct RecorderBusy;

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// (seconds since the recording started, pressures), in arrival order.
    pub samples: Vec<(f64, Pressures)>,
    /// Samples dropped past [`MAX_RECORDED_SAMPLES`].
    pub dropped: u64,
}

#[derive(Debug, Default)]
struct State {
    started: Option<Instant>,
    recording: Recording,
}

/// The shared recorder of one serial link.
#[derive(Debug, Default)]
pub struct PressureRecorder {
    active: AtomicBool,
    state: Mutex<State>,
}

fn lock(m: &Mutex<State>) -> MutexGuard<'_, State> {
    // Plain data: a panic elsewhere cannot leave it torn.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

impl PressureRecorder {
    /// Starts a recording.
    ///
    /// # Errors
    /// [`RecorderBusy`] if one is running.
    pub fn start(&self) -> Result<(), RecorderBusy> {
        let mut state = lock(&self.state);
        if self.active.load(Ordering::Acquire) {
            return Err(RecorderBusy);
        }
        *state = State {
            started: Some(Instant::now()),
            recording: Recording::default(),
        };
        self.active.store(true, Ordering::Release);
        Ok(())
    }

    /// Ends the recording and hands over what it holds (empty if none ran).
    pub fn finish(&self) -> Recording {
        let mut state = lock(&self.state);
        self.active.store(false, Ordering::Release);
        state.started = None;
        std::mem::take(&mut state.recording)
    }

    /// Whether a recording is running.
    #[must_use]
    pub fn is_recording(&self) -> bool {
        self.active.load(Ordering::Acquire)
    }

    /// Appends a sample read at `at` (the reader thread's call).
    pub fn push(&self, at: Instant, pressures: &Pressures) {
        if !self.active.load(Ordering::Acquire) {
            return;
        }
        let mut state = lock(&self.state);
        let Some(started) = state.started else {
            return;
        };
        let t_s = at.saturating_duration_since(started).as_secs_f64();
        let rec = &mut state.recording;
        if rec.samples.len() < MAX_RECORDED_SAMPLES {
            rec.samples.push((t_s, *pressures));
        } else {
            rec.dropped += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_only_while_on_and_refuses_a_second_start() {
        let rec = PressureRecorder::default();
        let p = Pressures {
            chambers: [1.0, 2.0, 3.0, 4.0],
            vacuum: 5.0,
        };
        rec.push(Instant::now(), &p);
        rec.start().expect("start");
        assert_eq!(rec.start(), Err(RecorderBusy));
        rec.push(Instant::now(), &p);
        rec.push(Instant::now(), &p);
        let done = rec.finish();
        assert_eq!(done.samples.len(), 2);
        assert!(done.samples[1].0 >= done.samples[0].0);
        assert!(!rec.is_recording());
        rec.push(Instant::now(), &p);
        assert!(rec.finish().samples.is_empty());
    }
}
