//! The person's wrench from a ROS 2 topic (`--sensor ros2:/TOPIC`): a
//! force-torque sensor a lab already publishes as
//! `geometry_msgs/msg/WrenchStamped`, in place of the MIGHTY cup. A link
//! like the serial one: its own reader thread takes each sample, judges it
//! with the same plausibility gate (`PlausibilityGate::check_wrench`: the
//! non-finite rule and the wrench's jump rules, a step confirmed by its
//! second sample, a run of refusals halting as implausible), and
//! publishes it with its verdict in a [`latest_sample`] cell, stamped when
//! it was taken, so the control thread judges its freshness (the
//! supervisor's stale limit) exactly as a MIGHTY sample's. Its counters
//! are read through [`WrenchHealthReader`], its gate's through
//! [`GateBoard`].
//!
//! Two refusals of its own, before the gate: a sample in another frame
//! than the one configured (a wrench in the sensor's frame, applied as if
//! in {B}, would push the robot the wrong way), and a sample whose stamp
//! is not after the last one taken (a duplicate, or a reordered or
//! replayed one). Both are counted and never published.
//!
//! A WrenchStamped carries no pressures and no chamber forces: the
//! published sample's are zero, so the barrier has nothing to hold
//! (f_m ≤ 0). A backend that uses this link must run without the
//! barrier's chamber forces or refuse `bap` (docs/ros2.md).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustdds::no_key::DataReader;
use rustdds::{CDRDeserializerAdapter, DomainParticipant, TopicKind};
use tandem_core::mighty::Pressures;
use tandem_core::mighty::plausibility::{PlausibilityConfig, PlausibilityGate};
use tandem_core::ros2::msgs::{RosMessage, Time, WrenchStamped};
use tandem_core::ros2::names::dds_topic;

use super::{Ros2Error, qos};
use crate::links::latest_sample::{SamplePublisher, SampleReader, SensorSample, latest_sample};
use crate::links::sensor_gate::GateBoard;

/// The `--sensor` prefix that names a ROS 2 topic.
pub const SENSOR_PREFIX: &str = "ros2:";

/// How long the reader thread sleeps when no sample waits (the latency it
/// adds at most; RustDDS's own threads receive meanwhile).
const POLL_INTERVAL: Duration = Duration::from_millis(1);

/// The topic of `--sensor ros2:/TOPIC`, or `None` for a serial port.
#[must_use]
pub fn sensor_topic(arg: &str) -> Option<&str> {
    arg.strip_prefix(SENSOR_PREFIX)
}

/// The link's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchInputConfig {
    /// The ROS 2 topic (absolute, or relative to `namespace`).
    pub topic: String,
    /// The namespace a relative topic goes under.
    pub namespace: String,
    /// The frame the wrench must be in: {B}, `base_link`.
    pub frame_id: String,
    /// The gate's limits (`[go1.plausibility]`, as for the MIGHTY cup).
    pub plausibility: PlausibilityConfig,
}

/// The link's counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WrenchHealth {
    /// Samples taken from DDS.
    pub received: u64,
    /// Published with the gate's verdict (accepted or not).
    pub published: u64,
    /// The gate refused (published, with the verdict, for the loop to hold zero).
    pub rejected: u64,
    /// Refused for a frame other than the configured one.
    pub wrong_frame: u64,
    /// Refused for a stamp not after the last one.
    pub out_of_order: u64,
    /// Samples DDS could not read.
    pub unreadable: u64,
    /// The reader thread runs.
    pub running: bool,
}

#[derive(Debug, Default)]
struct Counters {
    received: AtomicU64,
    published: AtomicU64,
    rejected: AtomicU64,
    wrong_frame: AtomicU64,
    out_of_order: AtomicU64,
    unreadable: AtomicU64,
    running: AtomicBool,
}

/// A clonable view of the counters (loads only).
#[derive(Debug, Clone)]
pub struct WrenchHealthReader {
    counters: Arc<Counters>,
}

impl WrenchHealthReader {
    /// The counters now.
    #[must_use]
    pub fn health(&self) -> WrenchHealth {
        let c = &*self.counters;
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        WrenchHealth {
            received: load(&c.received),
            published: load(&c.published),
            rejected: load(&c.rejected),
            wrong_frame: load(&c.wrong_frame),
            out_of_order: load(&c.out_of_order),
            unreadable: load(&c.unreadable),
            running: c.running.load(Ordering::Relaxed),
        }
    }
}

/// What became of one message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Taken {
    /// Published with the gate's verdict.
    Published(SensorSample),
    /// In another frame: dropped.
    WrongFrame,
    /// Not after the last stamp: dropped.
    OutOfOrder,
}

/// The judging of each message, apart from DDS (a plain struct with one
/// step function, so it is tested without a network).
#[derive(Debug)]
pub struct WrenchJudge {
    gate: PlausibilityGate,
    frame_id: String,
    last_stamp: Option<Time>,
    seq: u64,
}

fn after(stamp: Time, last: Time) -> bool {
    (stamp.sec, stamp.nanosec) > (last.sec, last.nanosec)
}

impl WrenchJudge {
    /// A judge with `config`'s frame and limits.
    ///
    /// # Errors
    /// The limits break their rules.
    pub fn new(config: &WrenchInputConfig) -> Result<Self, Ros2Error> {
        let gate = PlausibilityGate::new(config.plausibility).map_err(|e| Ros2Error::Dds {
            what: "the wrench input's plausibility limits",
            reason: format!("{}: {}", e.field, e.rule),
        })?;
        Ok(Self {
            gate,
            frame_id: config.frame_id.clone(),
            last_stamp: None,
            seq: 0,
        })
    }

    /// Judges `msg`, taken at `received_at`.
    pub fn step(&mut self, msg: &WrenchStamped, received_at: Instant) -> Taken {
        if msg.header.frame_id != self.frame_id {
            return Taken::WrongFrame;
        }
        let stamp = msg.header.stamp;
        if self.last_stamp.is_some_and(|last| !after(stamp, last)) {
            return Taken::OutOfOrder;
        }
        self.last_stamp = Some(stamp);
        let w = &msg.wrench;
        let u_h = [w.force.x, w.force.y, w.torque.z];
        let verdict = self.gate.check_wrench(&u_h);
        self.seq += 1;
        Taken::Published(SensorSample {
            seq: self.seq,
            received_at,
            pressures: Pressures {
                chambers: [0.0; 4],
                vacuum: 0.0,
            },
            chamber_forces_n: [0.0; 4],
            u_h,
            vacuum_lost: false,
            verdict,
        })
    }

    /// The gate's counters.
    #[must_use]
    pub fn gate(&self) -> &PlausibilityGate {
        &self.gate
    }
}

/// Books one message and publishes it if it is to be.
fn handle(
    judge: &mut WrenchJudge,
    msg: &WrenchStamped,
    publisher: &SamplePublisher,
    counters: &Counters,
    board: &GateBoard,
) {
    counters.received.fetch_add(1, Ordering::Relaxed);
    match judge.step(msg, Instant::now()) {
        Taken::Published(sample) => {
            if !sample.verdict.is_accepted() {
                counters.rejected.fetch_add(1, Ordering::Relaxed);
            }
            publisher.publish(&sample);
            board.store(judge.gate().counts());
            counters.published.fetch_add(1, Ordering::Relaxed);
        }
        Taken::WrongFrame => {
            counters.wrong_frame.fetch_add(1, Ordering::Relaxed);
        }
        Taken::OutOfOrder => {
            counters.out_of_order.fetch_add(1, Ordering::Relaxed);
        }
    }
}

type Reader = DataReader<WrenchStamped, CDRDeserializerAdapter<WrenchStamped>>;

/// The running link: the latest sample, the counters, the gate's board.
#[derive(Debug)]
pub struct Ros2WrenchLink {
    samples: SampleReader,
    health: WrenchHealthReader,
    gate_board: Arc<GateBoard>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Ros2WrenchLink {
    /// Subscribes to the topic on `dp` (sensor-data QoS: best effort, so
    /// it matches a best-effort and a reliable sensor) and starts the
    /// reader thread `ros2-wrench`.
    ///
    /// # Errors
    /// A topic name that breaks ROS 2's rules, invalid limits, a DDS
    /// refusal, or no thread.
    pub fn open(dp: &DomainParticipant, config: &WrenchInputConfig) -> Result<Self, Ros2Error> {
        let mut judge = WrenchJudge::new(config)?;
        let name = dds_topic(&config.namespace, &config.topic)?;
        let qos = qos::sensor_data();
        let topic = dp
            .create_topic(
                name,
                WrenchStamped::TYPE_NAME.to_owned(),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(|e| Ros2Error::dds("creating the wrench topic", &e))?;
        let subscriber = dp
            .create_subscriber(&qos)
            .map_err(|e| Ros2Error::dds("creating the wrench subscriber", &e))?;
        let mut reader: Reader = subscriber
            .create_datareader_no_key_cdr::<WrenchStamped>(&topic, Some(qos))
            .map_err(|e| Ros2Error::dds("creating the wrench reader", &e))?;
        let (publisher, samples) = latest_sample();
        let counters = Arc::new(Counters::default());
        let gate_board = GateBoard::new(config.plausibility);
        let stop = Arc::new(AtomicBool::new(false));
        let thread = {
            let counters = counters.clone();
            let board = gate_board.clone();
            let stop = stop.clone();
            std::thread::Builder::new()
                .name("ros2-wrench".into())
                .spawn(move || {
                    counters.running.store(true, Ordering::Relaxed);
                    while !stop.load(Ordering::Relaxed) {
                        match reader.take_next_sample() {
                            Ok(Some(s)) => {
                                handle(&mut judge, s.value(), &publisher, &counters, &board);
                            }
                            Ok(None) => std::thread::sleep(POLL_INTERVAL),
                            Err(_) => {
                                counters.unreadable.fetch_add(1, Ordering::Relaxed);
                            }
                        }
                    }
                    counters.running.store(false, Ordering::Relaxed);
                })?
        };
        Ok(Self {
            samples,
            health: WrenchHealthReader { counters },
            gate_board,
            stop,
            thread: Some(thread),
        })
    }

    /// A reader of the latest sample (clone it into the control thread).
    #[must_use]
    pub fn samples(&self) -> SampleReader {
        self.samples.clone()
    }

    /// A reader of the link's counters.
    #[must_use]
    pub fn health_reader(&self) -> WrenchHealthReader {
        self.health.clone()
    }

    /// The gate's counters (for `GET /api/state`).
    #[must_use]
    pub fn gate_board(&self) -> Arc<GateBoard> {
        self.gate_board.clone()
    }
}

impl Drop for Ros2WrenchLink {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
#[path = "wrench_input_tests.rs"]
mod tests;
