//! What became of each queued command, shared lock-free between the API
//! (which queued it and waits) and the control thread (which applies it):
//! one atomic word per sequence number, `seq << 8 | state`, in a ring of
//! [`SLOTS`] slots.
//!
//! It makes a request either applied and confirmed, or withdrawn and
//! never applied (DESIGN §8 "one owner per state"): the thread *claims* a
//! command (pending → taken) before applying it and skips one the API has
//! withdrawn; the API withdraws (pending → withdrawn) when it gives up, and
//! when the withdrawal loses the race it waits for the outcome instead.

use std::sync::atomic::{AtomicU64, Ordering};

use tandem_core::control::Refusal;

/// Slots in the ring: commands that can be unresolved or unread at once.
pub const SLOTS: usize = 1024;

const PENDING: u8 = 0;
const TAKEN: u8 = 1;
const APPLIED: u8 = 2;
const WITHDRAWN: u8 = 3;
/// Refused with [`Refusal`] code `c`: `REFUSED_BASE + c`.
const REFUSED_BASE: u8 = 16;
/// A parameter set the controller refused.
const PARAMS_REFUSED: u8 = 15;

/// The outcome of one command, as the API learns it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Queued, not yet taken by the loop.
    Pending,
    /// The loop is applying it (this tick).
    Taken,
    /// Applied.
    Applied,
    /// Refused by the state machine.
    Refused(Refusal),
    /// A parameter set the controller refused.
    ParamsRefused,
    /// Withdrawn by the API before the loop took it: never applied.
    Withdrawn,
    /// The slot has been reused by a newer command (more than [`SLOTS`]
    /// commands since): the outcome is no longer known.
    Lost,
}

/// The ring of outcome slots.
#[derive(Debug)]
pub struct Outcomes {
    slots: Box<[AtomicU64]>,
}

impl Default for Outcomes {
    fn default() -> Self {
        Self {
            slots: (0..SLOTS).map(|_| AtomicU64::new(0)).collect(),
        }
    }
}

fn word(seq: u64, state: u8) -> u64 {
    (seq << 8) | u64::from(state)
}

impl Outcomes {
    fn slot(&self, seq: u64) -> &AtomicU64 {
        &self.slots[(seq as usize) % SLOTS]
    }

    /// API, before queueing `seq`: marks it pending. False when the slot
    /// still holds an unresolved older command (nothing is changed then).
    pub fn open(&self, seq: u64) -> bool {
        let slot = self.slot(seq);
        let old = slot.load(Ordering::Acquire);
        let old_state = (old & 0xff) as u8;
        if old != 0 && (old_state == PENDING || old_state == TAKEN) {
            return false;
        }
        slot.compare_exchange(old, word(seq, PENDING), Ordering::AcqRel, Ordering::Acquire)
            .is_ok()
    }

    /// Control thread: claims `seq` for applying. False if it was
    /// withdrawn (skip it then).
    pub fn claim(&self, seq: u64) -> bool {
        self.slot(seq)
            .compare_exchange(
                word(seq, PENDING),
                word(seq, TAKEN),
                Ordering::AcqRel,
                Ordering::Acquire,
            )
            .is_ok()
    }

    /// Control thread: the result of a claimed command.
    pub fn resolve(&self, seq: u64, outcome: Result<(), Option<Refusal>>) {
        let state = match outcome {
            Ok(()) => APPLIED,
            Err(Some(r)) => REFUSED_BASE + r.code(),
            Err(None) => PARAMS_REFUSED,
        };
        self.slot(seq).store(word(seq, state), Ordering::Release);
    }

    /// API: withdraws `seq` unless the loop has taken it. Returns the
    /// outcome after the attempt ([`Outcome::Withdrawn`] on success).
    pub fn withdraw(&self, seq: u64) -> Outcome {
        match self.slot(seq).compare_exchange(
            word(seq, PENDING),
            word(seq, WITHDRAWN),
            Ordering::AcqRel,
            Ordering::Acquire,
        ) {
            Ok(_) => Outcome::Withdrawn,
            Err(_) => self.get(seq),
        }
    }

    /// The outcome of `seq` now.
    #[must_use]
    pub fn get(&self, seq: u64) -> Outcome {
        let w = self.slot(seq).load(Ordering::Acquire);
        if w >> 8 != seq {
            return Outcome::Lost;
        }
        match (w & 0xff) as u8 {
            PENDING => Outcome::Pending,
            TAKEN => Outcome::Taken,
            APPLIED => Outcome::Applied,
            WITHDRAWN => Outcome::Withdrawn,
            PARAMS_REFUSED => Outcome::ParamsRefused,
            s => Refusal::from_code(s.wrapping_sub(REFUSED_BASE))
                .map_or(Outcome::Lost, Outcome::Refused),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn applied_or_withdrawn_never_both() {
        let o = Outcomes::default();
        assert!(o.open(1));
        assert_eq!(o.get(1), Outcome::Pending);
        assert_eq!(o.withdraw(1), Outcome::Withdrawn);
        assert!(!o.claim(1), "a withdrawn command is skipped");

        assert!(o.open(2));
        assert!(o.claim(2));
        assert_eq!(o.withdraw(2), Outcome::Taken, "too late to withdraw");
        o.resolve(2, Ok(()));
        assert_eq!(o.get(2), Outcome::Applied);
        assert_eq!(o.withdraw(2), Outcome::Applied);

        assert!(o.open(3));
        assert!(o.claim(3));
        o.resolve(3, Err(Some(Refusal::EstopLatched)));
        assert_eq!(o.get(3), Outcome::Refused(Refusal::EstopLatched));
        assert!(o.open(4));
        assert!(o.claim(4));
        o.resolve(4, Err(None));
        assert_eq!(o.get(4), Outcome::ParamsRefused);
    }

    #[test]
    fn a_slot_is_reused_only_once_resolved() {
        let o = Outcomes::default();
        let seq = 5;
        let later = seq + SLOTS as u64;
        assert!(o.open(seq));
        assert!(!o.open(later), "pending: not reusable");
        assert!(o.claim(seq));
        assert!(!o.open(later), "taken: not reusable");
        o.resolve(seq, Ok(()));
        assert!(o.open(later));
        assert_eq!(o.get(seq), Outcome::Lost);
        assert_eq!(o.get(later), Outcome::Pending);
    }
}
