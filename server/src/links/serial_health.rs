//! The MIGHTY reader thread's counters: atomics it bumps, and a clonable
//! reader that snapshots them for the control thread and the API.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use serde::Serialize;
use tandem_core::protocol::schemars::{self, JsonSchema};

/// Serial link health (a snapshot of the reader thread's counters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct SerialHealth {
    /// Lines parsed and published.
    pub lines_ok: u64,
    /// Lines dropped: wrong field count, not a number, not UTF-8.
    pub malformed: u64,
    /// Lines dropped for exceeding the maximum length.
    pub overlong: u64,
    /// Leading fragments dropped after an open (the port opened mid-line).
    pub partial_dropped: u64,
    /// Read errors (device gone, hang-up); each is followed by a reopen.
    pub read_errors: u64,
    /// Successful reopens after an error.
    pub reopens: u64,
    /// Whether the port is open now.
    pub connected: bool,
}

/// The counters the reader thread bumps.
#[derive(Debug, Default)]
pub(crate) struct Counters {
    pub(crate) lines_ok: AtomicU64,
    pub(crate) malformed: AtomicU64,
    pub(crate) overlong: AtomicU64,
    pub(crate) partial_dropped: AtomicU64,
    pub(crate) read_errors: AtomicU64,
    pub(crate) reopens: AtomicU64,
    pub(crate) connected: AtomicBool,
}

/// A clonable view of the serial link's counters, for the control thread
/// or the API (loads only, never blocks).
#[derive(Debug, Clone)]
pub struct SerialHealthReader {
    counters: Arc<Counters>,
}

impl SerialHealthReader {
    pub(crate) fn new(counters: Arc<Counters>) -> Self {
        Self { counters }
    }

    /// Whether the port is open now (one atomic load).
    #[must_use]
    pub fn connected(&self) -> bool {
        self.counters.connected.load(Ordering::Relaxed)
    }

    /// The counters now.
    #[must_use]
    pub fn health(&self) -> SerialHealth {
        let c = &*self.counters;
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        SerialHealth {
            lines_ok: load(&c.lines_ok),
            malformed: load(&c.malformed),
            overlong: load(&c.overlong),
            partial_dropped: load(&c.partial_dropped),
            read_errors: load(&c.read_errors),
            reopens: load(&c.reopens),
            connected: c.connected.load(Ordering::Relaxed),
        }
    }
}
