//! Operator commands into the control thread: `Copy` values through a
//! lock-free SPSC ring. The API side serialises its producers behind a
//! mutex; the control thread only pops, so it never waits.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use rtrb::{Consumer, Producer, RingBuffer};
use tandem_core::control::ControlRequest;
use tandem_core::params::Params;
use thiserror::Error;

/// One command, tagged with its sequence number; the loop reports the last
/// one it applied in every telemetry record (`cmd_seq`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlCommand {
    /// start | stop | estop | reset.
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
}

impl ControlCommand {
    /// Its sequence number.
    #[must_use]
    pub fn seq(&self) -> u64 {
        match self {
            Self::Request { seq, .. } | Self::Params { seq, .. } => *seq,
        }
    }
}

/// Why a command could not be queued.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum InboxError {
    /// The ring is full (the loop is not draining it).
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
}

/// Commands that fit between two ticks.
const INBOX_LEN: usize = 64;

impl ControlInbox {
    /// The inbox and the control thread's end.
    #[must_use]
    pub fn new() -> (Self, Consumer<ControlCommand>) {
        let (tx, rx) = RingBuffer::new(INBOX_LEN);
        (
            Self {
                tx: Mutex::new(tx),
                next_seq: AtomicU64::new(1),
            },
            rx,
        )
    }

    /// Queues the command `make(seq)` builds, returning its sequence
    /// number. Numbers increase in queue order.
    ///
    /// # Errors
    /// [`InboxError`]; nothing is queued then.
    pub fn send(&self, make: impl FnOnce(u64) -> ControlCommand) -> Result<u64, InboxError> {
        let mut tx = self.tx.lock().map_err(|_| InboxError::Closed)?;
        if tx.is_abandoned() {
            return Err(InboxError::Closed);
        }
        if tx.is_full() {
            return Err(InboxError::Full);
        }
        let seq = self.next_seq.fetch_add(1, Ordering::Relaxed);
        tx.push(make(seq)).map_err(|_| InboxError::Full)?;
        Ok(seq)
    }
}
