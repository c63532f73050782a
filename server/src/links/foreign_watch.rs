//! When a robot's state was last heard from another writer on its topic
//! (a stand-in or a second robot on the DDS domain), for the Go2's and a
//! ROS 2 base's links alike: while one was heard within [`CONTESTED_HOLD`]
//! the link cannot tell which robot it talks to, reads `down`, and
//! nothing walks (a command on the domain reaches every robot listening).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// How long a foreign writer contests the link after it was last heard.
pub const CONTESTED_HOLD: Duration = Duration::from_secs(1);

const NEVER: u64 = u64::MAX;

/// The last foreign state's time, in an atomic (the link's thread writes,
/// the control thread reads with one load).
#[derive(Debug)]
pub struct ForeignWatch {
    epoch: Instant,
    at_ns: AtomicU64,
}

impl Default for ForeignWatch {
    fn default() -> Self {
        Self {
            epoch: Instant::now(),
            at_ns: AtomicU64::new(NEVER),
        }
    }
}

fn ns_since(epoch: Instant, at: Instant) -> u64 {
    u64::try_from(at.saturating_duration_since(epoch).as_nanos()).unwrap_or(NEVER - 1)
}

impl ForeignWatch {
    /// A foreign state was heard now.
    pub fn note(&self) {
        self.at_ns
            .store(ns_since(self.epoch, Instant::now()), Ordering::Relaxed);
    }

    /// One was heard within [`CONTESTED_HOLD`] of `now`.
    #[must_use]
    pub fn contested(&self, now: Instant) -> bool {
        let at = self.at_ns.load(Ordering::Relaxed);
        at != NEVER
            && ns_since(self.epoch, now).saturating_sub(at)
                < u64::try_from(CONTESTED_HOLD.as_nanos()).unwrap_or(NEVER)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contested_for_the_hold_after_the_last_foreign_state() {
        let w = ForeignWatch::default();
        assert!(!w.contested(Instant::now()), "none heard yet");
        w.note();
        let now = Instant::now();
        assert!(w.contested(now));
        assert!(w.contested(now + CONTESTED_HOLD / 2));
        assert!(!w.contested(now + CONTESTED_HOLD + Duration::from_millis(1)));
    }
}
