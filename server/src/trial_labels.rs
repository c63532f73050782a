//! The labels of the next trials: set by `PUT /api/trial` or a
//! start that carries them, read by the API and by the recorder thread at
//! each trial's start. The control thread never touches it, so a plain
//! mutex is enough (held only to clone or swap a few short strings).

use std::sync::{Mutex, MutexGuard, PoisonError};

use tandem_core::protocol::trial::TrialLabels;

/// The current labels, shared as `Arc<LabelStore>`.
#[derive(Debug, Default)]
pub struct LabelStore {
    labels: Mutex<TrialLabels>,
}

impl LabelStore {
    /// A store holding `labels`.
    #[must_use]
    pub fn new(labels: TrialLabels) -> Self {
        Self {
            labels: Mutex::new(labels),
        }
    }

    fn lock(&self) -> MutexGuard<'_, TrialLabels> {
        // A panic while holding it cannot leave half a value: every write
        // is one assignment.
        self.labels.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The labels now.
    #[must_use]
    pub fn get(&self) -> TrialLabels {
        self.lock().clone()
    }

    /// Replaces the labels (validate them first).
    pub fn set(&self, labels: TrialLabels) {
        *self.lock() = labels;
    }

    /// Replaces the labels and returns the ones they replaced.
    pub fn swap(&self, labels: TrialLabels) -> TrialLabels {
        std::mem::replace(&mut *self.lock(), labels)
    }

    /// Puts `previous` back if the store still holds `ours` (a start that
    /// set labels and was then refused changes nothing; a PUT that came in
    /// between wins).
    pub fn restore(&self, ours: &TrialLabels, previous: TrialLabels) {
        let mut now = self.lock();
        if *now == *ours {
            *now = previous;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn subject(s: &str) -> TrialLabels {
        TrialLabels {
            subject: s.into(),
            ..TrialLabels::default()
        }
    }

    #[test]
    fn set_get_swap_restore() {
        let store = LabelStore::default();
        assert_eq!(store.get(), TrialLabels::default());
        store.set(subject("S1"));
        assert_eq!(store.get(), subject("S1"));
        let previous = store.swap(subject("S2"));
        assert_eq!(previous, subject("S1"));
        store.restore(&subject("S2"), previous.clone());
        assert_eq!(store.get(), subject("S1"), "restored");
        store.set(subject("S3"));
        store.restore(&subject("S2"), previous);
        assert_eq!(store.get(), subject("S3"), "a later set wins");
    }
}
