//! Every open HTTP connection, its phase, and who gives way at the cap.
//!
//! Found by a hostile test: 1,100 idle connections used up the descriptors and
//! the REST e-stop could not get in. The registry holds at most `max`
//! connections (a cap below the descriptor limit). A newcomer is never
//! made to wait: at the cap the oldest connection that has no request in
//! progress is closed for it (an idle keep-alive or one still trickling
//! its headers), else the oldest with a request in progress; WebSocket
//! connections (upgraded, bounded by `telemetry.max_clients` and evicted
//! by their own rule) are never chosen. So a flood of idle or slow clients
//! only ever closes itself, and an e-stop on a fresh connection is served.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU8, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::Notify;
use tokio::time::Instant;

/// Connections being closed for the cap that may still hold their
/// descriptor; past this many the accept loop waits (at most
/// `EVICTION_WAIT`) for them to close, then refuses the newcomer
/// (accepts and closes it), so descriptors stay bounded even when the
/// closing tasks are slow to run.
pub const EVICTION_SLACK: usize = 32;

/// The longest the accept loop waits for evicted connections to close.
pub const EVICTION_WAIT: Duration = Duration::from_millis(20);

/// Where a connection is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    /// Waiting for the first byte of a request (fresh, or keep-alive).
    Idle = 0,
    /// Bytes of a request head arrived, the head is not complete.
    Head = 1,
    /// A request is being handled or its response sent.
    Busy = 2,
    /// Upgraded (WebSocket): HTTP no longer owns it.
    Upgraded = 3,
    /// Chosen to close for the cap; closing.
    Evicting = 4,
}

impl Phase {
    fn from_u8(v: u8) -> Self {
        match v {
            0 => Self::Idle,
            1 => Self::Head,
            2 => Self::Busy,
            3 => Self::Upgraded,
            _ => Self::Evicting,
        }
    }
}

/// One connection's shared state: its phase and since when (ms after the
/// registry's epoch), written by its own task, read by the accept loop.
#[derive(Debug)]
pub struct Slot {
    phase: AtomicU8,
    since_ms: AtomicU64,
    /// Signalled when the connection is chosen to close for the cap.
    pub evict: Notify,
    epoch: Instant,
}

impl Slot {
    /// The phase now.
    #[must_use]
    pub fn phase(&self) -> Phase {
        Phase::from_u8(self.phase.load(Ordering::Acquire))
    }

    /// When the phase began.
    #[must_use]
    pub fn since(&self) -> Instant {
        self.epoch + Duration::from_millis(self.since_ms.load(Ordering::Acquire))
    }

    fn now_ms(&self) -> u64 {
        u64::try_from(self.epoch.elapsed().as_millis()).unwrap_or(u64::MAX)
    }

    /// Moves `from` → `to` (stamped now); false if it was in another phase
    /// (an eviction or an upgrade is never undone).
    fn step(&self, from: Phase, to: Phase) -> bool {
        let stamped = self
            .phase
            .compare_exchange(from as u8, to as u8, Ordering::AcqRel, Ordering::Acquire)
            .is_ok();
        if stamped {
            self.since_ms.store(self.now_ms(), Ordering::Release);
        }
        stamped
    }

    /// Bytes arrived: an idle connection starts its header clock.
    pub fn bytes_read(&self) {
        if self.phase.load(Ordering::Relaxed) == Phase::Idle as u8 {
            self.step(Phase::Idle, Phase::Head);
        }
    }

    /// A complete request head reached the service.
    pub fn request_began(&self) {
        if !self.step(Phase::Idle, Phase::Busy) {
            self.step(Phase::Head, Phase::Busy);
        }
    }

    /// The response was sent (or dropped): idle again, keep-alive clock on.
    pub fn request_ended(&self) {
        self.step(Phase::Busy, Phase::Idle);
    }

    /// HTTP gave the socket up (a WebSocket upgrade).
    pub fn upgraded(&self) {
        for from in [Phase::Idle, Phase::Head, Phase::Busy] {
            if self.step(from, Phase::Upgraded) {
                return;
            }
        }
    }
}

/// What the accept loop does with a newcomer.
#[derive(Debug)]
pub enum Admission {
    /// Serve it; the guard frees its place when the socket is dropped.
    Admitted(SlotGuard),
    /// Close it at once: nothing can give way.
    Refused,
}

/// Which connection gives way for a newcomer at the cap: the oldest
/// without a request in progress (idle or mid-head, by the time its phase
/// began), else the oldest busy one; never an upgraded or closing one.
/// Pure, so the policy is tested apart from sockets.
#[must_use]
pub fn choose_victim(slots: impl IntoIterator<Item = (u64, Phase, Instant)>) -> Option<u64> {
    let mut quiet: Option<(Instant, u64)> = None;
    let mut busy: Option<(Instant, u64)> = None;
    for (id, phase, since) in slots {
        let pick = match phase {
            Phase::Idle | Phase::Head => &mut quiet,
            Phase::Busy => &mut busy,
            Phase::Upgraded | Phase::Evicting => continue,
        };
        if pick.is_none_or(|(t, i)| (since, id) < (t, i)) {
            *pick = Some((since, id));
        }
    }
    quiet.or(busy).map(|(_, id)| id)
}

/// The counters of `GET /api/state`'s `connections`: a wire type, so it
/// lives in the one contract.
pub use tandem_core::protocol::state::ConnectionReport;

#[derive(Debug, Default)]
struct Counters {
    accepted: AtomicU64,
    evicted_idle: AtomicU64,
    evicted_busy: AtomicU64,
    refused: AtomicU64,
    header_timeouts: AtomicU64,
    idle_timeouts: AtomicU64,
    accept_errors: AtomicU64,
}

#[derive(Debug, Default)]
struct Table {
    next_id: u64,
    slots: HashMap<u64, Arc<Slot>>,
}

/// The registry (one per server, shared with `GET /api/state`).
#[derive(Debug)]
pub struct Connections {
    max: usize,
    descriptor_limit: u64,
    epoch: Instant,
    table: Mutex<Table>,
    evicting: AtomicUsize,
    /// Signalled when an evicted connection has closed.
    freed: Notify,
    counters: Counters,
}

/// A connection's place in the registry; dropping it (with the socket it
/// travels with) frees the place.
#[derive(Debug)]
pub struct SlotGuard {
    id: u64,
    slot: Arc<Slot>,
    owner: Arc<Connections>,
}

impl SlotGuard {
    /// The connection's shared state.
    #[must_use]
    pub fn slot(&self) -> &Arc<Slot> {
        &self.slot
    }
}

impl Drop for SlotGuard {
    fn drop(&mut self) {
        // Under the table's lock, as the eviction that counted it was.
        if let Ok(mut t) = self.owner.table.lock() {
            if self.slot.phase() == Phase::Evicting {
                self.owner.evicting.fetch_sub(1, Ordering::AcqRel);
                self.owner.freed.notify_waiters();
            }
            t.slots.remove(&self.id);
        }
    }
}

/// Why a connection was closed by the server (for the counters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Closed {
    /// No complete request head within the header timeout.
    HeaderTimeout,
    /// Idle past the keep-alive timeout.
    IdleTimeout,
}

impl Connections {
    /// A registry for at most `max` connections under a descriptor limit.
    #[must_use]
    pub fn new(max: usize, descriptor_limit: u64) -> Self {
        Self {
            max: max.max(1),
            descriptor_limit,
            epoch: Instant::now(),
            table: Mutex::new(Table::default()),
            evicting: AtomicUsize::new(0),
            freed: Notify::new(),
            counters: Counters::default(),
        }
    }

    /// Registers a newcomer, choosing a connection to close for it at the
    /// cap. Never waits on any connection.
    pub fn admit(self: &Arc<Self>) -> Admission {
        let Ok(mut t) = self.table.lock() else {
            return Admission::Refused;
        };
        self.counters.accepted.fetch_add(1, Ordering::Relaxed);
        let evicting = self.evicting.load(Ordering::Acquire);
        let live = t.slots.len().saturating_sub(evicting);
        if live >= self.max && (evicting >= EVICTION_SLACK || !self.evict_one(&t)) {
            self.counters.refused.fetch_add(1, Ordering::Relaxed);
            return Admission::Refused;
        }
        let id = t.next_id;
        t.next_id += 1;
        let slot = Arc::new(Slot {
            phase: AtomicU8::new(Phase::Idle as u8),
            since_ms: AtomicU64::new(0),
            evict: Notify::new(),
            epoch: self.epoch,
        });
        slot.since_ms.store(slot.now_ms(), Ordering::Release);
        t.slots.insert(id, slot.clone());
        Admission::Admitted(SlotGuard {
            id,
            slot,
            owner: self.clone(),
        })
    }

    /// With [`EVICTION_SLACK`] evicted connections still closing, waits
    /// until one has closed, at most `within` (their tasks may not have
    /// run yet during a burst of connects).
    pub async fn wait_for_evictions(&self, within: Duration) {
        let deadline = Instant::now() + within;
        while self.evicting.load(Ordering::Acquire) >= EVICTION_SLACK {
            let freed = self.freed.notified();
            let mut freed = std::pin::pin!(freed);
            freed.as_mut().enable();
            if self.evicting.load(Ordering::Acquire) < EVICTION_SLACK
                || tokio::time::timeout_at(deadline, freed).await.is_err()
            {
                return;
            }
        }
    }

    /// Accept failed with the descriptors used up: close the connection
    /// that would give way to a newcomer, so the next accept can succeed.
    pub fn make_room(&self) {
        if let Ok(t) = self.table.lock() {
            self.evict_one(&t);
        }
    }

    /// Chooses a connection to give way and tells it to close; false if
    /// none can.
    fn evict_one(&self, t: &Table) -> bool {
        let victim = choose_victim(t.slots.iter().map(|(&id, s)| (id, s.phase(), s.since())));
        let Some(slot) = victim.and_then(|id| t.slots.get(&id)) else {
            return false;
        };
        // The connection's task may move it on meanwhile (a byte arrived):
        // take whatever phase it is in, unless it was upgraded.
        let was = loop {
            let was = slot.phase();
            if matches!(was, Phase::Upgraded | Phase::Evicting) {
                return false;
            }
            if slot.step(was, Phase::Evicting) {
                break was;
            }
        };
        self.evicting.fetch_add(1, Ordering::AcqRel);
        slot.evict.notify_one();
        let counter = if was == Phase::Busy {
            &self.counters.evicted_busy
        } else {
            &self.counters.evicted_idle
        };
        counter.fetch_add(1, Ordering::Relaxed);
        true
    }

    /// Counts a connection the server closed on a timeout.
    pub fn closed(&self, why: Closed) {
        let c = match why {
            Closed::HeaderTimeout => &self.counters.header_timeouts,
            Closed::IdleTimeout => &self.counters.idle_timeouts,
        };
        c.fetch_add(1, Ordering::Relaxed);
    }

    /// Counts a failed accept.
    pub fn accept_failed(&self) {
        self.counters.accept_errors.fetch_add(1, Ordering::Relaxed);
    }

    /// Connections still served as HTTP (not upgraded).
    #[must_use]
    pub fn http_open(&self) -> usize {
        self.table.lock().map_or(0, |t| {
            t.slots
                .values()
                .filter(|s| s.phase() != Phase::Upgraded)
                .count()
        })
    }

    /// The counters now.
    #[must_use]
    pub fn report(&self) -> ConnectionReport {
        let c = &self.counters;
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        ConnectionReport {
            open: self.table.lock().map_or(0, |t| t.slots.len()),
            max: self.max,
            descriptor_limit: self.descriptor_limit,
            accepted: get(&c.accepted),
            evicted_idle: get(&c.evicted_idle),
            evicted_busy: get(&c.evicted_busy),
            refused: get(&c.refused),
            header_timeouts: get(&c.header_timeouts),
            idle_timeouts: get(&c.idle_timeouts),
            accept_errors: get(&c.accept_errors),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(ms: u64) -> Instant {
        static BASE: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
        *BASE.get_or_init(Instant::now) + Duration::from_millis(ms)
    }

    #[test]
    fn the_oldest_quiet_connection_gives_way_before_any_busy_one() {
        let slots = [
            (1, Phase::Busy, at(0)),
            (2, Phase::Idle, at(30)),
            (3, Phase::Head, at(20)),
            (4, Phase::Upgraded, at(1)),
        ];
        assert_eq!(choose_victim(slots), Some(3));
        let busy_only = [(5, Phase::Busy, at(9)), (6, Phase::Busy, at(3))];
        assert_eq!(choose_victim(busy_only), Some(6));
        let untouchable = [(7, Phase::Upgraded, at(0)), (8, Phase::Evicting, at(0))];
        assert_eq!(choose_victim(untouchable), None);
        assert_eq!(choose_victim([]), None);
    }

    #[tokio::test]
    async fn at_the_cap_a_newcomer_closes_the_oldest_idle_one() {
        let reg = Arc::new(Connections::new(2, 1024));
        let Admission::Admitted(a) = reg.admit() else {
            panic!("first")
        };
        tokio::time::sleep(Duration::from_millis(2)).await;
        let Admission::Admitted(b) = reg.admit() else {
            panic!("second")
        };
        b.slot().request_began();
        let Admission::Admitted(c) = reg.admit() else {
            panic!("third")
        };
        assert_eq!(a.slot().phase(), Phase::Evicting, "the idle one goes");
        assert_eq!(b.slot().phase(), Phase::Busy);
        let r = reg.report();
        assert_eq!((r.open, r.evicted_idle, r.evicted_busy), (3, 1, 0));
        drop(a);
        let r = reg.report();
        assert_eq!(r.open, 2);
        // Next: b is busy, c idle → c goes.
        let Admission::Admitted(_d) = reg.admit() else {
            panic!("fourth")
        };
        assert_eq!(c.slot().phase(), Phase::Evicting);
        assert_eq!(reg.report().evicted_idle, 2);
    }

    #[test]
    fn upgraded_connections_are_never_closed_and_then_newcomers_are_refused() {
        let reg = Arc::new(Connections::new(1, 1024));
        let Admission::Admitted(ws) = reg.admit() else {
            panic!("first")
        };
        ws.slot().upgraded();
        assert!(matches!(reg.admit(), Admission::Refused));
        assert_eq!(ws.slot().phase(), Phase::Upgraded);
        assert_eq!(reg.report().refused, 1);
    }

    #[test]
    fn descriptors_stay_bounded_while_evictions_are_pending() {
        let reg = Arc::new(Connections::new(4, 1024));
        let mut held = Vec::new();
        let mut refused = 0;
        for _ in 0..200 {
            match reg.admit() {
                Admission::Admitted(g) => held.push(g),
                Admission::Refused => refused += 1,
            }
        }
        // Nobody closed anything: at most the cap plus the slack are held.
        assert_eq!(held.len(), 4 + EVICTION_SLACK);
        assert_eq!(refused, 200 - held.len());
    }

    #[tokio::test]
    async fn the_accept_loop_waits_for_a_closing_connection_not_for_ever() {
        let reg = Arc::new(Connections::new(1, 1024));
        let mut held: Vec<_> = (0..=EVICTION_SLACK)
            .filter_map(|_| match reg.admit() {
                Admission::Admitted(g) => Some(g),
                Admission::Refused => None,
            })
            .collect();
        assert_eq!(held.len(), 1 + EVICTION_SLACK);
        let t0 = Instant::now();
        reg.wait_for_evictions(Duration::from_millis(30)).await;
        assert!(t0.elapsed() >= Duration::from_millis(30), "nobody closed");
        let evicted = held.remove(0);
        let closing = tokio::spawn(async move {
            tokio::time::sleep(Duration::from_millis(5)).await;
            drop(evicted);
        });
        let t0 = Instant::now();
        reg.wait_for_evictions(Duration::from_secs(5)).await;
        assert!(t0.elapsed() < Duration::from_secs(2), "woken by the close");
        closing.await.expect("closing task");
        assert!(matches!(reg.admit(), Admission::Admitted(_)));
    }

    #[test]
    fn an_eviction_is_never_undone_by_the_connection_itself() {
        let reg = Arc::new(Connections::new(1, 1024));
        let Admission::Admitted(a) = reg.admit() else {
            panic!("first")
        };
        let Admission::Admitted(_b) = reg.admit() else {
            panic!("second")
        };
        for step in [Slot::bytes_read, Slot::request_began, Slot::request_ended] {
            step(a.slot());
            assert_eq!(a.slot().phase(), Phase::Evicting);
        }
        a.slot().upgraded();
        assert_eq!(a.slot().phase(), Phase::Evicting);
    }
}
