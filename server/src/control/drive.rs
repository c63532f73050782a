//! Manual drive's way into the control thread: the one drive
//! connection (`/ws/drive`) pushes each valid message, stamped with its
//! arrival on CLOCK_MONOTONIC, into a lock-free SPSC ring; the control
//! thread takes the newest at each tick and hands the supervisor its
//! target and its age on the tick clock, which is where the lease is
//! checked ([`tandem_core::control::DriveIntent::holds`]). Only messages
//! that arrived after the tick that entered manual drive count, so a
//! drive never starts from a message sent before it was asked for; the
//! entry itself asks for rest, so the drive waits one lease, standing,
//! for the console's first message.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use rtrb::{Consumer, Producer, RingBuffer};
use tandem_core::control::DriveIntent;

/// Messages the ring holds: a second of them at 50 Hz (the thread takes
/// them every 2 ms, so it never fills while the loop runs).
pub const DRIVE_RING: usize = 64;

/// One valid drive message, or the console's release.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveMessage {
    /// [v_x, v_y, ω] asked for; zero for a release.
    pub v: [f64; 3],
    /// Its arrival (CLOCK_MONOTONIC ns).
    pub received_ns: u64,
    /// The console released the deadman (or its socket closed).
    pub released: bool,
}

/// The control thread's side: the newest message that counts.
#[derive(Debug)]
pub struct DriveReader {
    ring: Consumer<DriveMessage>,
    held: Option<DriveMessage>,
    /// Messages before this (CLOCK_MONOTONIC ns) do not count.
    since_ns: u64,
}

impl DriveReader {
    /// Only messages arriving at or after `now_ns` count from here on
    /// (the loop calls it when it applies a manual request), and the entry
    /// itself counts as one that asks for rest: the drive holds still for
    /// one lease while the console's first message comes, and ends if
    /// none does.
    pub fn begin(&mut self, now_ns: u64) {
        self.held = Some(DriveMessage {
            v: [0.0; 3],
            received_ns: now_ns,
            released: false,
        });
        self.since_ns = now_ns;
    }

    /// Takes every message waiting (no allocation, no lock) and returns
    /// the newest valid one's target and age at `now_ns`; `None` after a
    /// release or when none counts.
    pub fn intent(&mut self, now_ns: u64) -> Option<DriveIntent> {
        while let Ok(m) = self.ring.pop() {
            if m.received_ns < self.since_ns {
                continue;
            }
            self.held = (!m.released).then_some(m);
        }
        self.held.map(|m| DriveIntent {
            v: m.v,
            age_s: now_ns.saturating_sub(m.received_ns) as f64 * 1e-9,
        })
    }
}

/// The API's side: the ring's producer, who holds the drive, and the
/// counters `GET /api/state` reports.
#[derive(Debug)]
pub struct DriveHandle {
    ring: Mutex<Producer<DriveMessage>>,
    held: AtomicBool,
    /// Valid messages passed on.
    pub accepted: AtomicU64,
    /// Messages refused (not a number, out of range, malformed, seq not
    /// increasing): dropped, the lease not renewed.
    pub refused: AtomicU64,
    /// Second drive connections refused.
    pub refused_connections: AtomicU64,
    /// Holders closed for sending nothing valid for `drive.slot_idle_ms`.
    pub slot_timeouts: AtomicU64,
}

/// The pair: the API's handle and the control thread's reader.
#[must_use]
pub fn drive_channel() -> (DriveHandle, DriveReader) {
    let (tx, rx) = RingBuffer::new(DRIVE_RING);
    (
        DriveHandle {
            ring: Mutex::new(tx),
            held: AtomicBool::new(false),
            accepted: AtomicU64::new(0),
            refused: AtomicU64::new(0),
            refused_connections: AtomicU64::new(0),
            slot_timeouts: AtomicU64::new(0),
        },
        DriveReader {
            ring: rx,
            held: None,
            since_ns: 0,
        },
    )
}

/// The drive, held by one connection until dropped (which releases it).
#[derive(Debug)]
pub struct DriveLease {
    handle: Arc<DriveHandle>,
}

impl DriveHandle {
    /// Takes the drive for one connection; `None` while another holds it.
    pub fn take(self: &Arc<Self>) -> Option<DriveLease> {
        self.held
            .compare_exchange(false, true, Ordering::AcqRel, Ordering::Acquire)
            .ok()
            .map(|_| DriveLease {
                handle: self.clone(),
            })
    }

    /// Whether a connection holds the drive.
    #[must_use]
    pub fn is_held(&self) -> bool {
        self.held.load(Ordering::Acquire)
    }

    fn push(&self, m: DriveMessage) -> bool {
        // The lock is the API's only (one drive connection at a time);
        // the control thread pops lock-free on the other end.
        self.ring.lock().is_ok_and(|mut tx| tx.push(m).is_ok())
    }
}

impl DriveLease {
    /// Passes on a valid target, stamped now.
    pub fn send(&self, v: [f64; 3]) -> bool {
        let sent = self.handle.push(DriveMessage {
            v,
            received_ns: crate::clock::now_ns(),
            released: false,
        });
        self.handle
            .accepted
            .fetch_add(u64::from(sent), Ordering::Relaxed);
        sent
    }

    /// The console released the deadman.
    pub fn release(&self) {
        let _ = self.handle.push(DriveMessage {
            v: [0.0; 3],
            received_ns: crate::clock::now_ns(),
            released: true,
        });
    }
}

impl Drop for DriveLease {
    /// A closed or dropped connection releases the drive at once.
    fn drop(&mut self) {
        self.release();
        self.handle.held.store(false, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp)] // the targets pass through unchanged
    fn the_newest_message_counts_a_release_ends_it_and_old_ones_never_do() {
        let (handle, mut reader) = drive_channel();
        let handle = Arc::new(handle);
        let lease = handle.take().expect("free");
        assert!(handle.take().is_none(), "one connection at a time");
        lease.send([0.1, 0.0, 0.0]);
        // Sent before the drive began: ignored.
        let began = crate::clock::now_ns();
        reader.begin(began);
        // The entry holds still for one lease; the earlier message is gone.
        let entry = reader.intent(began).expect("the entry");
        assert_eq!((entry.v, entry.age_s), ([0.0; 3], 0.0));
        lease.send([0.2, 0.0, 0.0]);
        lease.send([0.25, 0.0, 0.1]);
        let now = crate::clock::now_ns() + 5_000_000;
        let intent = reader.intent(now).expect("a message");
        assert_eq!(intent.v, [0.25, 0.0, 0.1]);
        assert!(intent.age_s >= 0.005, "{intent:?}");
        // Held while nothing new comes (the age grows; the lease is the
        // supervisor's to judge).
        let later = reader.intent(now + 1_000_000_000).expect("held");
        assert!(later.age_s > 1.0);
        lease.release();
        assert_eq!(reader.intent(now), None, "released");
        lease.send([0.1, 0.0, 0.0]);
        assert!(reader.intent(crate::clock::now_ns()).is_some());
        // Dropping the connection releases and frees the drive.
        drop(lease);
        assert_eq!(reader.intent(crate::clock::now_ns()), None);
        assert!(!handle.is_held() && handle.take().is_some());
        assert_eq!(handle.accepted.load(Ordering::Relaxed), 4);
    }
}
