//! The e-stop path into the control thread: one atomic word holding the
//! latest press ([`EstopPress::pack`]: number and source). It bypasses the
//! command ring, so a full ring or a slow handler cannot delay an e-stop;
//! the loop reads it after the tick's queued commands (DESIGN §8: the
//! e-stop wins within a tick).

use std::sync::atomic::{AtomicU64, Ordering};

use tandem_core::control::{EstopPress, EstopSource};

/// Presses the e-stop: the next number, with `source`. Lock-free (one CAS
/// loop), so the control thread may call it too (on shutdown).
pub fn press(word: &AtomicU64, source: EstopSource) -> EstopPress {
    let old = word
        .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |w| {
            Some(EstopPress::next_word(w, source))
        })
        .unwrap_or_else(|w| w);
    EstopPress::unpack(EstopPress::next_word(old, source)).unwrap_or(EstopPress { seq: 1, source })
}

/// The latest press, if any.
#[must_use]
pub fn latest(word: &AtomicU64) -> Option<EstopPress> {
    EstopPress::unpack(word.load(Ordering::SeqCst))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presses_count_up_from_one_with_their_source() {
        let w = AtomicU64::new(0);
        assert_eq!(latest(&w), None);
        let a = press(&w, EstopSource::Rest);
        let b = press(&w, EstopSource::Dashboard);
        assert_eq!((a.seq, b.seq), (1, 2));
        assert_eq!(latest(&w), Some(b));
    }
}
