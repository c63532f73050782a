//! Automation's arming as the API shares it: one atomic word, the e-stop
//! press number the operator armed after (`tandem_core::control::
//! AutomationArm`), so checking it against the e-stop word needs no lock
//! and a press after the arming disarms it without anyone writing here.

use std::sync::atomic::{AtomicU64, Ordering};

use tandem_core::control::{AutomationArm, EstopPress};

/// The word while disarmed.
const DISARMED: u64 = u64::MAX;

/// Automation's arming.
#[derive(Debug)]
pub struct AutomationBoard(AtomicU64);

impl Default for AutomationBoard {
    fn default() -> Self {
        Self(AtomicU64::new(DISARMED))
    }
}

fn latest_seq(estop_word: u64) -> u64 {
    EstopPress::unpack(estop_word).map_or(0, |p| p.seq)
}

impl AutomationBoard {
    /// Arms it after the latest press the e-stop word holds.
    pub fn arm(&self, estop_word: u64) {
        self.0.store(latest_seq(estop_word), Ordering::SeqCst);
    }

    /// Disarms it.
    pub fn disarm(&self) {
        self.0.store(DISARMED, Ordering::SeqCst);
    }

    /// The arming as it stands.
    #[must_use]
    pub fn arm_state(&self) -> AutomationArm {
        let word = self.0.load(Ordering::SeqCst);
        AutomationArm {
            armed_at_press: (word != DISARMED).then_some(word),
        }
    }

    /// Whether it is armed given the e-stop word now.
    #[must_use]
    pub fn is_armed(&self, estop_word: u64) -> bool {
        self.arm_state().is_armed(latest_seq(estop_word))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::control::EstopSource;

    #[test]
    fn a_press_after_the_arming_disarms_it() {
        let board = AutomationBoard::default();
        assert!(!board.is_armed(0));
        board.arm(0);
        assert!(board.is_armed(0));
        let one = EstopPress::next_word(0, EstopSource::Script);
        assert!(!board.is_armed(one), "pressed since");
        board.arm(one);
        assert!(board.is_armed(one));
        board.disarm();
        assert!(!board.is_armed(one));
    }
}
