//! The Go2 link's counters, written by the DDS thread and the control
//! thread in relaxed atomics and read by `GET /api/state` as a snapshot.

use std::sync::atomic::{AtomicBool, AtomicI64, AtomicU64, Ordering};
use std::time::Instant;

use serde::Serialize;

use crate::links::foreign_watch::ForeignWatch;
use tandem_core::protocol::schemars::{self, JsonSchema};

/// Shared counters.
#[derive(Debug, Default)]
pub struct Go2Health {
    /// When a foreign state last came.
    foreign_at: ForeignWatch,
    states: AtomicU64,
    foreign: AtomicU64,
    repeated: AtomicU64,
    state_ring_full: AtomicU64,
    command_ring_full: AtomicU64,
    moves: AtomicU64,
    stop_moves: AtomicU64,
    watchdog_stops: AtomicU64,
    replies: AtomicU64,
    reply_errors: AtomicU64,
    last_reply_code: AtomicI64,
    last_reply_ns: AtomicU64,
    api_version_ok: AtomicBool,
    write_errors: AtomicU64,
    relock: AtomicBool,
}

/// The snapshot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Go2HealthReport {
    /// States accepted from the robot's writer.
    pub states: u64,
    /// States from another writer on the topic, ignored (a stand-in or
    /// a second robot on the domain must not pass for this one).
    pub foreign: u64,
    /// Another writer was heard within the last second: the link reads
    /// `down` and nothing walks (Moves would reach every service on the
    /// domain, whichever robot's state is read).
    pub contested: bool,
    /// States whose stamp did not move, ignored (a stuck publisher).
    pub repeated: u64,
    /// States or commands a full ring dropped.
    pub dropped: u64,
    /// Move requests published.
    pub moves: u64,
    /// StopMove requests published.
    pub stop_moves: u64,
    /// Stops the DDS thread made because the loop's commands stopped.
    pub watchdog_stops: u64,
    /// Replies to Tandem's requests.
    pub replies: u64,
    /// Replies with a non-zero code.
    pub reply_errors: u64,
    /// The last reply's code (0: ok).
    pub last_reply_code: Option<i64>,
    /// Request → reply of the last replied call (ms).
    pub last_reply_ms: Option<f64>,
    /// The sport service answered Tandem's api version call.
    pub api_version_ok: bool,
    /// Writes RustDDS refused.
    pub write_errors: u64,
}

fn add(c: &AtomicU64) {
    c.fetch_add(1, Ordering::Relaxed);
}

impl Go2Health {
    pub(super) fn count_state(&self) {
        add(&self.states);
    }
    pub(super) fn count_foreign(&self) {
        add(&self.foreign);
        self.foreign_at.note();
    }

    /// Another writer of the state was heard within
    /// [`crate::links::foreign_watch::CONTESTED_HOLD`] of `now` (control
    /// thread: one atomic load).
    #[must_use]
    pub fn contested(&self, now: Instant) -> bool {
        self.foreign_at.contested(now)
    }
    pub(super) fn count_repeated(&self) {
        add(&self.repeated);
    }
    pub(super) fn count_state_ring_full(&self) {
        add(&self.state_ring_full);
    }
    pub(super) fn count_ring_full(&self) {
        add(&self.command_ring_full);
    }
    pub(super) fn count_move(&self) {
        add(&self.moves);
    }
    pub(super) fn count_stop_move(&self) {
        add(&self.stop_moves);
    }
    pub(super) fn count_watchdog_stop(&self) {
        add(&self.watchdog_stops);
    }
    pub(super) fn count_write_error(&self) {
        add(&self.write_errors);
    }
    pub(super) fn reply(&self, code: i32, latency_ns: u64, api_version: bool) {
        add(&self.replies);
        if code != 0 {
            add(&self.reply_errors);
        }
        self.last_reply_code
            .store(i64::from(code), Ordering::Relaxed);
        self.last_reply_ns.store(latency_ns, Ordering::Relaxed);
        if api_version && code == 0 {
            self.api_version_ok.store(true, Ordering::Relaxed);
        }
    }
    pub(super) fn request_relock(&self) {
        self.relock.store(true, Ordering::Relaxed);
    }
    pub(super) fn take_relock(&self) -> bool {
        self.relock.swap(false, Ordering::Relaxed)
    }

    /// The counters now.
    #[must_use]
    pub fn report(&self) -> Go2HealthReport {
        let load = |c: &AtomicU64| c.load(Ordering::Relaxed);
        let replies = load(&self.replies);
        Go2HealthReport {
            states: load(&self.states),
            foreign: load(&self.foreign),
            contested: self.contested(Instant::now()),
            repeated: load(&self.repeated),
            dropped: load(&self.state_ring_full) + load(&self.command_ring_full),
            moves: load(&self.moves),
            stop_moves: load(&self.stop_moves),
            watchdog_stops: load(&self.watchdog_stops),
            replies,
            reply_errors: load(&self.reply_errors),
            last_reply_code: (replies > 0).then(|| self.last_reply_code.load(Ordering::Relaxed)),
            // ns of one call: far below 2^52
            last_reply_ms: (replies > 0)
                .then(|| self.last_reply_ns.load(Ordering::Relaxed) as f64 * 1e-6),
            api_version_ok: self.api_version_ok.load(Ordering::Relaxed),
            write_errors: load(&self.write_errors),
        }
    }
}
