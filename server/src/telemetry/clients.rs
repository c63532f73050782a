//! The telemetry clients' slots (DESIGN §4): a bounded set, a
//! client evicted once one send to it has waited longer than the stall
//! bound, and — when every slot is taken — the client stalled longest
//! making room for a new one, so a dashboard can always connect while any
//! slot is held by a socket that does not drain.
//!
//! A send to a healthy client returns as soon as the frame is in the
//! kernel's send buffer (microseconds); it waits only when that buffer is
//! full, i.e. when the peer has stopped reading. "Busy in one send since"
//! is therefore the measure of how far a client lags: the broadcast channel
//! already drops old messages for a slow reader, so a client that still
//! drains is never evicted for being slow, only one that does not drain.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use futures_util::FutureExt;
use tokio::sync::Notify;

/// A client in one send this long is stalled enough to be evicted to make
/// room for a new client when every slot is taken.
pub const STALLED_FOR_ADMISSION: Duration = Duration::from_millis(100);

/// Why a client's slot was taken away.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Eviction {
    /// One send waited longer than the stall bound.
    Stalled,
    /// Every slot was taken and this client was the one stalled longest.
    MadeRoom,
}

/// One connected client, shared by its task and the registry.
#[derive(Debug)]
struct Entry {
    id: u64,
    /// CLOCK_MONOTONIC (ns) when the pending send began; 0 when none is.
    busy_since_ns: AtomicU64,
    /// Set (once) when the registry evicted this client to make room.
    made_room: AtomicBool,
    wake: Notify,
}

/// Every slot and the counters `GET /api/state` shows.
#[derive(Debug)]
pub struct ClientRegistry {
    max: usize,
    stall_limit: Duration,
    slots: Mutex<Vec<Arc<Entry>>>,
    next_id: AtomicU64,
    evicted: AtomicU64,
}

/// A held slot; dropping it frees the slot.
#[derive(Debug)]
pub struct ClientSlot {
    registry: Arc<ClientRegistry>,
    entry: Arc<Entry>,
}

/// Every slot is held by a client that drains.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Full;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // The slots are plain data: a panicked holder leaves them consistent.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

fn nanos(d: Duration) -> u64 {
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

impl ClientRegistry {
    /// At most `max` clients (at least one); a send that waits longer than
    /// `stall_limit` evicts its client.
    #[must_use]
    pub fn new(max: usize, stall_limit: Duration) -> Self {
        Self {
            max: max.max(1),
            stall_limit,
            slots: Mutex::new(Vec::with_capacity(max.max(1))),
            next_id: AtomicU64::new(0),
            evicted: AtomicU64::new(0),
        }
    }

    /// Clients connected now.
    #[must_use]
    pub fn count(&self) -> usize {
        lock(&self.slots).len()
    }

    /// Clients evicted since start (stalled, or to make room).
    #[must_use]
    pub fn evicted(&self) -> u64 {
        self.evicted.load(Ordering::Relaxed)
    }

    /// The stall bound.
    #[must_use]
    pub fn stall_limit(&self) -> Duration {
        self.stall_limit
    }

    /// A slot for a new client at `now_ns` (CLOCK_MONOTONIC). When every
    /// slot is taken, the client busy in one send the longest, if that is
    /// at least [`STALLED_FOR_ADMISSION`], is evicted to make room.
    ///
    /// # Errors
    /// [`Full`]: every slot is held by a client that drains.
    pub fn admit(self: &Arc<Self>, now_ns: u64) -> Result<ClientSlot, Full> {
        let mut slots = lock(&self.slots);
        if slots.len() >= self.max {
            let victim = slots
                .iter()
                .enumerate()
                .filter_map(|(i, e)| {
                    let since = e.busy_since_ns.load(Ordering::Acquire);
                    (since != 0 && now_ns.saturating_sub(since) >= nanos(STALLED_FOR_ADMISSION))
                        .then_some((since, i))
                })
                .min()
                .map(|(_, i)| i)
                .ok_or(Full)?;
            let entry = slots.swap_remove(victim);
            entry.made_room.store(true, Ordering::Release);
            entry.wake.notify_one();
            self.evicted.fetch_add(1, Ordering::Relaxed);
        }
        let entry = Arc::new(Entry {
            id: self.next_id.fetch_add(1, Ordering::Relaxed),
            busy_since_ns: AtomicU64::new(0),
            made_room: AtomicBool::new(false),
            wake: Notify::new(),
        });
        slots.push(Arc::clone(&entry));
        Ok(ClientSlot {
            registry: Arc::clone(self),
            entry,
        })
    }

    /// Removes `entry` if it still holds a slot; true if it did.
    fn remove(&self, entry: &Entry) -> bool {
        let mut slots = lock(&self.slots);
        match slots.iter().position(|e| e.id == entry.id) {
            Some(i) => {
                slots.swap_remove(i);
                true
            }
            None => false,
        }
    }
}

impl ClientSlot {
    /// Runs one `send` to the client: it is evicted (the send abandoned,
    /// the slot freed, the eviction counted) if the send waits longer than
    /// the stall bound or the registry takes the slot for a new client.
    ///
    /// # Errors
    /// Why the client lost its slot.
    pub async fn send<F: Future>(&self, send: F) -> Result<F::Output, Eviction> {
        let entry = &self.entry;
        if entry.made_room.load(Ordering::Acquire) {
            return Err(Eviction::MadeRoom);
        }
        tokio::pin!(send);
        // A client that drains takes the frame at once: no timer, no
        // waiter (this runs for every message to every client).
        if let Some(out) = send.as_mut().now_or_never() {
            return Ok(out);
        }
        let wake = entry.wake.notified();
        tokio::pin!(wake);
        wake.as_mut().enable();
        if entry.made_room.load(Ordering::Acquire) {
            return Err(Eviction::MadeRoom);
        }
        entry
            .busy_since_ns
            .store(crate::clock::now_ns().max(1), Ordering::Release);
        let outcome = tokio::select! {
            out = send => Ok(out),
            () = wake => Err(Eviction::MadeRoom),
            () = tokio::time::sleep(self.registry.stall_limit) => Err(Eviction::Stalled),
        };
        entry.busy_since_ns.store(0, Ordering::Release);
        if matches!(outcome, Err(Eviction::Stalled)) && self.registry.remove(entry) {
            self.registry.evicted.fetch_add(1, Ordering::Relaxed);
        }
        outcome.map_err(|e| {
            // A stall racing an eviction to make room is counted once.
            if entry.made_room.load(Ordering::Acquire) {
                Eviction::MadeRoom
            } else {
                e
            }
        })
    }

    /// Resolves once the registry has taken this slot for a new client.
    pub async fn made_room(&self) {
        let wake = self.entry.wake.notified();
        tokio::pin!(wake);
        wake.as_mut().enable();
        if !self.entry.made_room.load(Ordering::Acquire) {
            wake.await;
        }
    }
}

impl Drop for ClientSlot {
    fn drop(&mut self) {
        self.registry.remove(&self.entry);
    }
}

#[cfg(test)]
#[path = "clients_tests.rs"]
mod tests;
