//! A ROS 2 mobile base as the robot (`--backend ros2`): any base with a
//! ROS 2 driver, told where to go on a `geometry_msgs/msg/Twist` topic
//! (`--cmd-vel`) and heard on a `nav_msgs/msg/Odometry` topic (`--odom`).
//!
//! As with the Go2, DDS lives on a thread of its own (`ros2-base`) and the
//! control thread meets it through two lock-free rings; the stop duty
//! ([`crate::links::stop_duty`]) is the link's: a zero Twist on entering a
//! stop, again every 100 ms while it lasts, on the loop's silence (20 ms),
//! on a forced stop and at close. A base driver's own command timeout is
//! its setting, never relied on. While walking a Twist goes out at most
//! every [`WALK_PERIOD`] (ROS 2 bases take tens of hertz), always the
//! newest command.

mod thread;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde::Serialize;
use tandem_core::protocol::schemars::{self, JsonSchema};

use crate::links::foreign_watch::ForeignWatch;
pub use crate::links::stop_duty::LinkCommand;

/// Shortest time between two walking Twists.
pub const WALK_PERIOD: Duration = Duration::from_millis(10);
/// Commands and states the rings hold.
const RING: usize = 256;

/// Where the link talks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BaseLinkConfig {
    /// The DDS domain (`ROS_DOMAIN_ID`).
    pub domain: u16,
    /// The command topic's DDS name (`rt/…`).
    pub cmd_vel: String,
    /// The odometry topic's DDS name (`rt/…`).
    pub odom: String,
}

/// One odometry sample, as the control thread keeps it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseState {
    /// When the link's thread took it.
    pub received_at: Instant,
    /// Its header stamp (s): fresh only while it moves.
    pub stamp_s: f64,
    /// x, y (m) in the odometry frame.
    pub position_m: [f64; 2],
    /// Yaw (rad) in the odometry frame.
    pub yaw_rad: f64,
    /// Body velocity [v_x, v_y, ω] in the child frame.
    pub velocity: [f64; 3],
}

/// The link's counters.
#[derive(Debug, Default)]
pub struct BaseHealth {
    foreign_at: ForeignWatch,
    relock: AtomicBool,
    states: AtomicU64,
    foreign: AtomicU64,
    repeated: AtomicU64,
    non_finite: AtomicU64,
    twists: AtomicU64,
    zero_twists: AtomicU64,
    watchdog_stops: AtomicU64,
    write_errors: AtomicU64,
    dropped: AtomicU64,
}

/// Their snapshot, for `GET /api/state`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct BaseHealthReport {
    /// Fresh odometry samples from the base's writer.
    pub states: u64,
    /// Samples from another writer on the topic, ignored.
    pub foreign: u64,
    /// Another writer was heard within the last second: the link reads
    /// `down` and nothing walks (a Twist reaches every base listening).
    pub contested: bool,
    /// Samples whose stamp did not move, ignored.
    pub repeated: u64,
    /// Samples with a non-finite pose or twist, ignored.
    pub non_finite: u64,
    /// Walking Twists published.
    pub twists: u64,
    /// Zero Twists published (every stop).
    pub zero_twists: u64,
    /// Stops the link made because the loop's commands stopped.
    pub watchdog_stops: u64,
    /// Writes RustDDS refused.
    pub write_errors: u64,
    /// States or commands a full ring dropped.
    pub dropped: u64,
}

impl BaseHealth {
    fn add(c: &AtomicU64) {
        c.fetch_add(1, Ordering::Relaxed);
    }

    fn count_foreign(&self) {
        Self::add(&self.foreign);
        self.foreign_at.note();
    }

    /// Another writer of the odometry was heard within
    /// [`crate::links::foreign_watch::CONTESTED_HOLD`] of `now` (control
    /// thread: one atomic load).
    #[must_use]
    pub fn contested(&self, now: Instant) -> bool {
        self.foreign_at.contested(now)
    }

    /// The counters now.
    #[must_use]
    pub fn report(&self) -> BaseHealthReport {
        let l = |c: &AtomicU64| c.load(Ordering::Relaxed);
        BaseHealthReport {
            states: l(&self.states),
            foreign: l(&self.foreign),
            contested: self.contested(Instant::now()),
            repeated: l(&self.repeated),
            non_finite: l(&self.non_finite),
            twists: l(&self.twists),
            zero_twists: l(&self.zero_twists),
            watchdog_stops: l(&self.watchdog_stops),
            write_errors: l(&self.write_errors),
            dropped: l(&self.dropped),
        }
    }
}

/// Why the link could not start.
#[derive(Debug, thiserror::Error)]
pub enum BaseLinkError {
    /// RustDDS refused an entity.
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
    #[error("starting the ros2-base thread: {0}")]
    Thread(#[from] std::io::Error),
}

/// The control thread's end of the link.
#[derive(Debug)]
pub struct BaseLink {
    commands: rtrb::Producer<LinkCommand>,
    states: rtrb::Consumer<BaseState>,
    latest: Option<BaseState>,
    health: Arc<BaseHealth>,
    forced: Arc<AtomicBool>,
    closing: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl BaseLink {
    /// Creates the participant and its two endpoints on the link's thread.
    ///
    /// # Errors
    /// [`BaseLinkError`] naming the entity RustDDS refused.
    pub fn open(config: &BaseLinkConfig) -> Result<Self, BaseLinkError> {
        let (commands, command_rx) = rtrb::RingBuffer::new(RING);
        let (state_tx, states) = rtrb::RingBuffer::new(RING);
        let health = Arc::new(BaseHealth::default());
        let forced = Arc::new(AtomicBool::new(false));
        let closing = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = std::sync::mpsc::sync_channel(1);
        let join = thread::spawn(
            config.clone(),
            thread::Ends {
                commands: command_rx,
                states: state_tx,
                health: Arc::clone(&health),
                forced: Arc::clone(&forced),
                closing: Arc::clone(&closing),
            },
            ready_tx,
        )?;
        match ready_rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(e),
            Err(_) => {
                return Err(BaseLinkError::Thread(std::io::Error::other(
                    "the ros2-base thread ended before it was ready",
                )));
            }
        }
        Ok(Self {
            commands,
            states,
            latest: None,
            health,
            forced,
            closing,
            thread: Some(join),
        })
    }

    /// Takes every state that arrived, keeping the newest (no allocation).
    pub fn drain(&mut self) {
        while let Ok(s) = self.states.pop() {
            self.latest = Some(s);
        }
    }

    /// The newest state taken.
    #[must_use]
    pub fn latest(&self) -> Option<BaseState> {
        self.latest
    }

    /// Age of the newest state at `now`.
    #[must_use]
    pub fn last_good_age(&self, now: Instant) -> Option<Duration> {
        self.latest
            .map(|s| now.saturating_duration_since(s.received_at))
    }

    /// Hands the tick's command to the link's thread (never blocks).
    pub fn send(&mut self, command: LinkCommand) {
        if self.commands.push(command).is_err() {
            BaseHealth::add(&self.health.dropped);
        }
    }

    /// Forgets the newest state and lets the link's thread take the next
    /// writer it hears (a driver restarted is a new writer).
    pub fn reset(&mut self) {
        self.latest = None;
        self.health.relock.store(true, Ordering::Relaxed);
    }

    /// The counters.
    #[must_use]
    pub fn health(&self) -> Arc<BaseHealth> {
        Arc::clone(&self.health)
    }

    /// The counters, borrowed (control thread: no reference count).
    #[must_use]
    pub fn health_ref(&self) -> &BaseHealth {
        &self.health
    }

    /// The panic hook's flag: from its setting on, only zero Twists.
    #[must_use]
    pub fn force_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.forced)
    }
}

impl Drop for BaseLink {
    fn drop(&mut self) {
        self.closing.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
