//! Operator commands into the control thread: `Copy` values through a
//! lock-free SPSC ring, each with an outcome slot ([`super::outcome`]).
//! The API side serialises its producers behind a mutex; the control
//! thread only pops, claims and resolves, so it never waits.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use rtrb::{Consumer, Producer, RingBuffer};
use tandem_core::control::{ControlRequest, Refusal};
use tandem_core::params::Params;
use thiserror::Error;

use super::outcome::{Outcome, Outcomes};

/// One command, tagged with its sequence number; the loop reports the last
/// one it processed in every telemetry record (`cmd_seq`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlCommand {
    /// start | stop | reset (e-stops bypass the ring: [`super::estop_signal`]).
    Request {
        /// Sequence number.
        seq: u64,
        /// The request.
        request: ControlRequest,
    },
    /// A whole validated parameter set, swapped in at the next tick.
    Params {
        /// Sequence number.
        seq: u64,
        /// The parameters.
        params: Params,
    },
    /// Enter (`true`) or leave shadow mode, judged by the loop against
    /// the tick it is applied before (`tandem_core::control::shadow_change`).
    Shadow {
        /// Sequence number.
        seq: u64,
        /// Shadow mode asked for.
        shadow: bool,
    },
}

impl ControlCommand {
    /// Its sequence number.
    #[must_use]
    pub fn seq(&self) -> u64 {
        match self {
            Self::Request { seq, .. } | Self::Params { seq, .. } | Self::Shadow { seq, .. } => *seq,
        }
    }
}

/// Why a command could not be queued.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum InboxError {
    /// The ring is full (the loop is not draining it), or too many
    /// commands await their outcome.
    #[error("the control loop's inbox is full")]
    Full,
    /// The control thread has gone.
    #[error("the control loop has stopped")]
    Closed,
}

/// The API's end of the inbox.
#[derive(Debug)]
pub struct ControlInbox {
    tx: Mutex<Producer<ControlCommand>>,
    next_seq: AtomicU64,
    outcomes: Arc<Outcomes>,
}

/// The control thread's end: pops only commands nobody withdrew.
#[derive(Debug)]
pub struct InboxReceiver {
    rx: Consumer<ControlCommand>,
    outcomes: Arc<Outcomes>,
}

/// Commands that fit between two ticks.
const INBOX_LEN: usize = 64;

impl ControlInbox {
    /// The inbox and the control thread's end.
    #[must_use]
    pub fn new() -> (Self, InboxReceiver) {
        let (tx, rx) = RingBuffer::new(INBOX_LEN);
        let outcomes = Arc::new(Outcomes::default());
        (
            Self {
                tx: Mutex::new(tx),
                next_seq: AtomicU64::new(1),
                outcomes: outcomes.clone(),
            },
            InboxReceiver { rx, outcomes },
        )
    }

    /// Queues the command `make(seq)` builds. The returned guard
    /// withdraws it when dropped unresolved (a handler that timed out, or
    /// whose client went away), so a command is never applied after its
    /// requester stopped waiting. Numbers increase in queue order.
    ///
    /// # Errors
    /// [`InboxError`]; nothing is queued then.
    pub fn send(
        &self,
        make: impl FnOnce(u64) -> ControlCommand,
    ) -> Result<QueuedCommand<'_>, InboxError> {
        let mut tx = self.tx.lock().map_err(|_| InboxError::Closed)?;
        if tx.is_abandoned() {
            return Err(InboxError::Closed);
        }
        if tx.is_full() {
            return Err(InboxError::Full);
        }
        let seq = self.next_seq.load(Ordering::Relaxed);
        if !self.outcomes.open(seq) {
            return Err(InboxError::Full);
        }
        self.next_seq.store(seq + 1, Ordering::Relaxed);
        tx.push(make(seq)).map_err(|_| InboxError::Full)?;
        Ok(QueuedCommand {
            seq,
            outcomes: &self.outcomes,
            settled: false,
        })
    }
}

/// A queued command the API waits on; withdrawn on drop unless settled.
#[derive(Debug)]
pub struct QueuedCommand<'a> {
    /// Its sequence number.
    pub seq: u64,
    outcomes: &'a Outcomes,
    settled: bool,
}

impl QueuedCommand<'_> {
    /// The outcome now (after the record showing `seq` it is final).
    #[must_use]
    pub fn outcome(&self) -> Outcome {
        self.outcomes.get(self.seq)
    }

    /// Gives up: withdraws the command if the loop has not taken it, and
    /// returns the outcome after the attempt. [`Outcome::Taken`] means the
    /// loop is applying it right now: wait for the final outcome then.
    pub fn withdraw(&mut self) -> Outcome {
        let outcome = self.outcomes.withdraw(self.seq);
        if outcome != Outcome::Pending {
            self.settled = !matches!(outcome, Outcome::Taken);
        }
        outcome
    }

    /// The caller has read a final outcome: nothing to withdraw on drop.
    pub fn settle(&mut self) {
        self.settled = true;
    }
}

impl Drop for QueuedCommand<'_> {
    fn drop(&mut self) {
        if !self.settled {
            self.outcomes.withdraw(self.seq);
        }
    }
}

impl InboxReceiver {
    /// The next command to apply, claimed; withdrawn ones are skipped
    /// (returned as `Err(seq)` so the loop can still report them seen).
    pub fn pop(&mut self) -> Option<Result<ControlCommand, u64>> {
        let cmd = self.rx.pop().ok()?;
        if self.outcomes.claim(cmd.seq()) {
            Some(Ok(cmd))
        } else {
            Some(Err(cmd.seq()))
        }
    }

    /// The result of a claimed command.
    pub fn resolve(&self, seq: u64, outcome: Result<(), Option<Refusal>>) {
        self.outcomes.resolve(seq, outcome);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn start(seq: u64) -> ControlCommand {
        ControlCommand::Request {
            seq,
            request: ControlRequest::Start,
        }
    }

    #[test]
    fn a_command_whose_requester_gave_up_is_never_applied() {
        let (inbox, mut rx) = ControlInbox::new();
        // Timed out (or the client went away): the guard is dropped unsettled.
        let seq = inbox.send(start).expect("queued").seq;
        assert_eq!(rx.pop(), Some(Err(seq)), "skipped, reported as seen");
        // Withdrawn explicitly before the loop took it.
        let mut cmd = inbox.send(start).expect("queued");
        assert_eq!(cmd.withdraw(), Outcome::Withdrawn);
        assert_eq!(rx.pop(), Some(Err(cmd.seq)));
        drop(cmd);
        // Taken first: the withdrawal loses and the outcome is the loop's.
        let mut cmd = inbox.send(start).expect("queued");
        let popped = rx.pop();
        assert_eq!(popped, Some(Ok(start(cmd.seq))));
        assert_eq!(cmd.withdraw(), Outcome::Taken);
        rx.resolve(cmd.seq, Ok(()));
        assert_eq!(cmd.outcome(), Outcome::Applied);
        cmd.settle();
        assert_eq!(rx.pop(), None);
    }
}
