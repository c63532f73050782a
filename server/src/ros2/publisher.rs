//! The writers and the thread that feeds them: one named OS thread (never
//! the control thread, never the request workers) reads the loop's records
//! off the telemetry broadcast, decimates them to each topic's rate
//! ([`super::rates`]), turns them into messages (`tandem_core::ros2::
//! from_record`) and writes. A slow DDS reader costs this thread, which
//! then lags on the broadcast and loses records (counted); the loop and
//! the other doors never wait for it. It ends when the broadcast does
//! (the pump's end, at shutdown).

use std::sync::Arc;
use std::sync::atomic::Ordering;

use rustdds::no_key::DataWriter;
use rustdds::{CDRSerializerAdapter, DomainParticipant, Publisher, TopicKind};
use serde::Serialize;
use tandem_core::control::{ControlMode, EstopPress, Fault};
use tandem_core::ros2::from_record;
use tandem_core::ros2::msgs::{
    DiagnosticArray, RosMessage, TfMessage, TwistStamped, WrenchStamped,
};
use tandem_core::ros2::names::dds_topic;
use tandem_core::ros2::telemetry_msg::Telemetry;
use tandem_core::telemetry::TelemetryRecord;
use tokio::sync::broadcast::{self, error::RecvError};

use super::rates::{self, Decimator};
use super::{Ros2Error, TopicPlan, qos};
use crate::telemetry::{Ros2Stats, TelemetryBatch};

/// The topics Tandem publishes: relative names go under the namespace.
pub const WRENCH: &str = "wrench";
/// The commanded body velocity.
pub const CMD_VEL: &str = "cmd_vel";
/// The record.
pub const TELEMETRY: &str = "telemetry";
/// The frames (global).
pub const TF: &str = "/tf";
/// The supervisor (global).
pub const DIAGNOSTICS: &str = "/diagnostics";

type Writer<M> = DataWriter<M, CDRSerializerAdapter<M>>;

/// The five writers.
pub struct Writers {
    wrench: Writer<WrenchStamped>,
    cmd_vel: Writer<TwistStamped>,
    tf: Writer<TfMessage>,
    diagnostics: Writer<DiagnosticArray>,
    telemetry: Writer<Telemetry>,
}

impl std::fmt::Debug for Writers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Writers")
    }
}

fn writer<M: RosMessage + Serialize>(
    dp: &DomainParticipant,
    publisher: &Publisher,
    namespace: &str,
    name: &str,
    qos: &rustdds::QosPolicies,
    plan: &mut Vec<TopicPlan>,
) -> Result<Writer<M>, Ros2Error> {
    let topic_name = dds_topic(namespace, name)?;
    let topic = dp
        .create_topic(
            topic_name.clone(),
            M::TYPE_NAME.to_owned(),
            qos,
            TopicKind::NoKey,
        )
        .map_err(|e| Ros2Error::dds("creating a topic", &e))?;
    let w = publisher
        .create_datawriter_no_key_cdr::<M>(&topic, Some(qos.clone()))
        .map_err(|e| Ros2Error::dds("creating a writer", &e))?;
    plan.push(TopicPlan {
        dds_topic: topic_name,
        dds_type: M::TYPE_NAME,
    });
    Ok(w)
}

impl Writers {
    /// Creates the writers under `namespace`, adding each to `plan`.
    ///
    /// # Errors
    /// DDS refused an entity, or a name breaks ROS 2's rules.
    pub fn create(
        dp: &DomainParticipant,
        namespace: &str,
        plan: &mut Vec<TopicPlan>,
    ) -> Result<Self, Ros2Error> {
        let publisher = dp
            .create_publisher(&qos::reliable(qos::DEFAULT_DEPTH))
            .map_err(|e| Ros2Error::dds("creating the publisher", &e))?;
        let sensor = qos::sensor_data();
        let state = qos::reliable(qos::DEFAULT_DEPTH);
        Ok(Self {
            wrench: writer(dp, &publisher, namespace, WRENCH, &sensor, plan)?,
            cmd_vel: writer(dp, &publisher, namespace, CMD_VEL, &state, plan)?,
            tf: writer(
                dp,
                &publisher,
                namespace,
                TF,
                &qos::reliable(qos::TF_DEPTH),
                plan,
            )?,
            diagnostics: writer(dp, &publisher, namespace, DIAGNOSTICS, &state, plan)?,
            telemetry: writer(dp, &publisher, namespace, TELEMETRY, &sensor, plan)?,
        })
    }
}

/// What the diagnostics publish on, besides their rate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Shown {
    control: ControlMode,
    fault: Option<Fault>,
    estop: Option<EstopPress>,
}

/// The rhythm of every topic, and what the diagnostics last showed.
#[derive(Debug)]
struct Schedule {
    wrench: Decimator,
    cmd_vel: Decimator,
    tf: Decimator,
    telemetry: Decimator,
    diagnostics: Decimator,
    shown: Option<Shown>,
    diagnostics_last: u64,
    /// A change came too soon after the last diagnostics: publish once
    /// the gap has passed, whatever the state is then.
    diagnostics_pending: bool,
}

impl Schedule {
    fn new(period_s: f64) -> Self {
        let every = |hz| Decimator::new(rates::every_ticks(hz, period_s));
        Self {
            wrench: every(rates::WRENCH_HZ),
            cmd_vel: every(rates::CMD_VEL_HZ),
            tf: every(rates::TF_HZ),
            telemetry: every(rates::TELEMETRY_HZ),
            diagnostics: every(rates::DIAGNOSTICS_HZ),
            shown: None,
            diagnostics_last: 0,
            diagnostics_pending: false,
        }
    }

    /// Whether the diagnostics are due: their rate, or a change of mode,
    /// fault or e-stop at most every [`rates::DIAGNOSTICS_MIN_TICKS`].
    fn diagnostics_due(&mut self, r: &TelemetryRecord) -> bool {
        let now = Shown {
            control: r.control,
            fault: r.fault,
            estop: r.estop,
        };
        self.diagnostics_pending |= self.shown != Some(now);
        let gap_passed = r.seq >= self.diagnostics_last + rates::DIAGNOSTICS_MIN_TICKS;
        let changed = self.diagnostics_pending && (gap_passed || self.shown.is_none());
        if self.diagnostics.due(r.seq) || changed {
            self.shown = Some(now);
            self.diagnostics_last = r.seq;
            self.diagnostics_pending = false;
            return true;
        }
        false
    }
}

/// Where the thread's inputs come from.
#[derive(Debug)]
pub struct Feed {
    /// The loop's records.
    pub records: broadcast::Receiver<Arc<TelemetryBatch>>,
    /// The loop's period (s).
    pub period_s: f64,
    /// Unix ns of the loop's t = 0.
    pub unix_at_t0_ns: u64,
    /// The backend's name, the diagnostics' hardware id.
    pub backend: &'static str,
}

/// Counts a write (the sample is gone either way: a refused one is
/// counted, never retried, so this thread keeps up with the loop).
#[allow(clippy::needless_pass_by_value)] // Takes the write's own result.
fn count<E>(books: &Ros2Stats, r: Result<(), E>) {
    let counter = if r.is_ok() {
        &books.written
    } else {
        &books.failed
    };
    counter.fetch_add(1, Ordering::Relaxed);
}

fn publish(w: &Writers, s: &mut Schedule, feed: &Feed, books: &Ros2Stats, r: &TelemetryRecord) {
    // t ≥ 0 and far below 2⁶⁴ ns.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let stamp = feed.unix_at_t0_ns + (r.t.max(0.0) * 1e9) as u64;
    if s.wrench.due(r.seq) {
        count(books, w.wrench.write(from_record::wrench(r, stamp), None));
    }
    if s.cmd_vel.due(r.seq) {
        count(books, w.cmd_vel.write(from_record::cmd_vel(r, stamp), None));
    }
    if s.tf.due(r.seq) {
        count(books, w.tf.write(from_record::tf(r, stamp), None));
    }
    if s.telemetry.due(r.seq) {
        count(
            books,
            w.telemetry.write(from_record::telemetry(r, stamp), None),
        );
    }
    if s.diagnostics_due(r) {
        let d = from_record::diagnostics(r, stamp, feed.backend);
        count(books, w.diagnostics.write(d, None));
    }
}

/// Starts the thread.
///
/// # Errors
/// The OS refused the thread.
pub fn spawn(
    writers: Writers,
    mut feed: Feed,
    books: Arc<Ros2Stats>,
    participant: DomainParticipant,
) -> std::io::Result<std::thread::JoinHandle<()>> {
    std::thread::Builder::new()
        .name("tandem-ros2".into())
        .spawn(move || {
            let mut schedule = Schedule::new(feed.period_s);
            loop {
                match feed.records.blocking_recv() {
                    Ok(batch) => {
                        for r in &batch.records {
                            publish(&writers, &mut schedule, &feed, &books, r);
                        }
                    }
                    Err(RecvError::Lagged(n)) => {
                        books.lost_records.fetch_add(n, Ordering::Relaxed);
                    }
                    Err(RecvError::Closed) => break,
                }
            }
            // The writers go before the participant that made them.
            drop(writers);
            drop(participant);
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagnostics_publish_on_their_rate_and_on_a_change() {
        let mut s = Schedule::new(0.002);
        let mut r = TelemetryRecord::default();
        let mut due = Vec::new();
        for seq in 0..1200 {
            r.seq = seq;
            r.control = if (300..700).contains(&seq) {
                ControlMode::Running
            } else {
                ControlMode::Idle
            };
            if seq == 305 {
                r.fault = Some(Fault::Overrun);
            }
            if seq == 306 {
                r.fault = None;
            }
            if s.diagnostics_due(&r) {
                due.push(seq);
            }
        }
        // 0 (first), 300 (running), 310 (the fault's flicker, published
        // once the minimum gap has passed, with the state then), 500 and
        // 1000 (the rate), 700 (idle).
        assert_eq!(due, [0, 300, 310, 500, 700, 1000]);
    }
}
