//! The Go2 link: Unitree's sport service over DDS (SDK2's topics and
//! messages, `tandem_core::go2`), on a thread of its own.
//!
//! DDS cannot meet the control thread's rules (a write serialises into a
//! fresh buffer and hands it to RustDDS's event loop), so the loop never
//! touches it: the control thread pushes each tick's [`Go2Command`] into
//! a lock-free ring and drains the robot's states from another
//! ([`Go2Link`]); the `go2-dds` thread ([`dds_thread`]) owns the
//! participant, publishes the requests and reads the states and replies.
//!
//! Stops are the link's own duty ([`crate::links::stop_duty`]), never the robot's: what a
//! Go2 does when Moves stop coming is not documented. The DDS thread sends
//! StopMove and a zero Move on entering a stop (the loop's stand command,
//! the panic hook's force flag, or no command from the loop for
//! [`WATCHDOG`]), repeats them while stopped, and sends them once more as
//! the link closes.

mod dds_thread;
mod health;
mod state;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

pub use health::{Go2Health, Go2HealthReport};
pub use state::Go2State;

pub use crate::links::stop_duty::{LinkCommand as Go2Command, WATCHDOG};
/// The DDS thread's poll period: its added latency, at most.
pub const POLL: Duration = Duration::from_micros(250);
/// Commands and states the rings hold (a tick's worth is one of each).
const RING: usize = 256;
/// State → Move latencies kept for a reader (`tandem bench dds`); without
/// one the ring fills and the newest are dropped, costing nothing.
const LATENCY_RING: usize = 8192;

/// Where and how the link talks.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Go2LinkConfig {
    /// The DDS domain (the Go2's is 0).
    pub domain: u16,
    /// The local address of the interface on the robot's network (its
    /// wired network is 192.168.123.0/24); `None`: every interface.
    pub interface: Option<std::net::IpAddr>,
}

/// Why the link could not start.
#[derive(Debug, thiserror::Error)]
pub enum Go2LinkError {
    /// RustDDS refused the participant or an endpoint.
    #[error("DDS on domain {domain}: {what}: {reason}")]
    Dds {
        /// The domain.
        domain: u16,
        /// Which entity.
        what: &'static str,
        /// RustDDS's words.
        reason: String,
    },
    /// The thread.
    #[error("starting the go2-dds thread: {0}")]
    Thread(#[from] std::io::Error),
}

/// A command and the state it answers (when that state arrived), so the
/// DDS thread can time state → Move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Tick {
    command: Go2Command,
    answers: Option<Instant>,
}

/// The control thread's end of the link.
#[derive(Debug)]
pub struct Go2Link {
    commands: rtrb::Producer<Tick>,
    latencies: rtrb::Consumer<Duration>,
    states: rtrb::Consumer<Go2State>,
    latest: Option<Go2State>,
    health: Arc<Go2Health>,
    forced: Arc<AtomicBool>,
    forced_sent: Arc<AtomicBool>,
    closing: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// The panic hook's path to the robot: the DDS thread obeys the flag
/// within one poll, whatever the control thread does.
#[derive(Debug, Clone)]
pub struct Go2ForceStop {
    forced: Arc<AtomicBool>,
    sent: Arc<AtomicBool>,
}

/// How long [`Go2ForceStop::force_and_wait`] waits for the StopMove.
pub const FORCE_WAIT: Duration = Duration::from_millis(100);
/// After the StopMove is written, time for RustDDS's event loop to send it
/// before the process may exit.
const FORCE_GRACE: Duration = Duration::from_millis(20);

impl Go2ForceStop {
    /// Stops the robot from now on (StopMove and zero Moves only).
    pub fn force(&self) {
        self.forced.store(true, Ordering::SeqCst);
    }

    /// [`Self::force`], then waits (at most [`FORCE_WAIT`]) until the DDS
    /// thread has written the StopMove and it has had time to leave: the
    /// panic hook exits the process right after, and a stop still in a
    /// queue is no stop.
    pub fn force_and_wait(&self) {
        self.force();
        let start = Instant::now();
        while !self.sent.load(Ordering::SeqCst) && start.elapsed() < FORCE_WAIT {
            std::thread::sleep(Duration::from_millis(1));
        }
        std::thread::sleep(FORCE_GRACE);
    }

    /// Whether a stop was forced.
    #[must_use]
    pub fn is_forced(&self) -> bool {
        self.forced.load(Ordering::Relaxed)
    }
}

impl Go2Link {
    /// Creates the participant and its endpoints on the DDS thread and
    /// waits until they exist (or failed).
    ///
    /// # Errors
    /// [`Go2LinkError`] naming the entity RustDDS refused.
    pub fn open(config: &Go2LinkConfig) -> Result<Self, Go2LinkError> {
        let (commands, command_rx) = rtrb::RingBuffer::new(RING);
        let (state_tx, states) = rtrb::RingBuffer::new(RING);
        let (latency_tx, latencies) = rtrb::RingBuffer::new(LATENCY_RING);
        let health = Arc::new(Go2Health::default());
        let forced = Arc::new(AtomicBool::new(false));
        let forced_sent = Arc::new(AtomicBool::new(false));
        let closing = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = std::sync::mpsc::sync_channel(1);
        let thread = dds_thread::spawn(
            config.clone(),
            dds_thread::Ends {
                commands: command_rx,
                states: state_tx,
                latencies: latency_tx,
                health: Arc::clone(&health),
                forced: Arc::clone(&forced),
                forced_sent: Arc::clone(&forced_sent),
                closing: Arc::clone(&closing),
            },
            ready_tx,
        )?;
        match ready_rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(e),
            Err(_) => {
                return Err(Go2LinkError::Thread(std::io::Error::other(
                    "the go2-dds thread ended before it was ready",
                )));
            }
        }
        Ok(Self {
            commands,
            latencies,
            states,
            latest: None,
            health,
            forced,
            forced_sent,
            closing,
            thread: Some(thread),
        })
    }

    /// Takes every state that has arrived, keeping the newest (control
    /// thread; no allocation, no syscall).
    pub fn drain(&mut self) {
        while let Ok(s) = self.states.pop() {
            self.latest = Some(s);
        }
    }

    /// The newest state taken.
    #[must_use]
    pub fn latest(&self) -> Option<Go2State> {
        self.latest
    }

    /// Age of the newest state at `now`; `None` before the first.
    #[must_use]
    pub fn last_good_age(&self, now: Instant) -> Option<Duration> {
        self.latest
            .map(|s| now.saturating_duration_since(s.received_at))
    }

    /// Hands the tick's command to the DDS thread (never blocks: a full
    /// ring drops it and the watchdog stops the robot if that lasts).
    pub fn send(&mut self, command: Go2Command) {
        let answers = self.latest.map(|s| s.received_at);
        if self.commands.push(Tick { command, answers }).is_err() {
            self.health.count_ring_full();
        }
    }

    /// Takes the state → Move latencies measured since the last call: from
    /// a state's arrival on the DDS thread to the publishing of the first
    /// Move the loop answered it with.
    pub fn take_latencies(&mut self, into: &mut Vec<Duration>) {
        while let Ok(d) = self.latencies.pop() {
            into.push(d);
        }
    }

    /// Forgets the newest state (a reset re-checks the link from scratch)
    /// and lets the DDS thread take a new robot.
    pub fn reset(&mut self) {
        self.latest = None;
        self.health.request_relock();
    }

    /// The counters `GET /api/state` shows.
    #[must_use]
    pub fn health(&self) -> Arc<Go2Health> {
        Arc::clone(&self.health)
    }

    /// The counters, borrowed (control thread: no reference count).
    #[must_use]
    pub fn health_ref(&self) -> &Go2Health {
        &self.health
    }

    /// The panic hook's handle.
    #[must_use]
    pub fn force_stop(&self) -> Go2ForceStop {
        Go2ForceStop {
            forced: Arc::clone(&self.forced),
            sent: Arc::clone(&self.forced_sent),
        }
    }
}

impl Drop for Go2Link {
    fn drop(&mut self) {
        // The DDS thread sends its last StopMove and zero Move, lets them
        // leave, and ends.
        self.closing.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A message as a DDS writer puts it on the wire: the 4-byte
/// encapsulation header of little-endian CDR (`00 01 00 00`), then the
/// CDR body, as RustDDS's writer encodes it. For checking the layout
/// against Unitree's SDK byte for byte.
///
/// # Errors
/// The encoder's refusal (a type CDR cannot carry).
pub fn wire_bytes<T: serde::Serialize>(value: &T) -> Result<Vec<u8>, String> {
    let body = rustdds::cdr_encoding::to_vec::<T, byteorder::LittleEndian>(value)
        .map_err(|e| e.to_string())?;
    let mut out = vec![0x00, 0x01, 0x00, 0x00];
    out.extend_from_slice(&body);
    Ok(out)
}
