//! Tandem as a ROS 2 participant on DDS (`tandem serve --ros2`,
//! docs/ros2.md): the measured wrench, the commanded velocity, the
//! frames, the supervisor's diagnostics and the whole record, published
//! with ROS 2's names (`/tandem/wrench` is the DDS topic
//! `rt/tandem/wrench`), its standard message types and QoS, so a lab's
//! `ros2 topic echo`, RViz, rqt and bags see Tandem without a bridge.
//!
//! Safety (DESIGN §8): a ROS 2 graph has no authentication (anyone on the
//! domain can write any topic), so the door is publish-only unless
//! `--ros2-control`: without it no reader exists at all. With it, the
//! e-stop and stop topics reach the loop through the operator layer, as
//! the Foxglove port's services do (the e-stop with source `ros2`); there
//! is no reset and no start from ROS 2, so nothing on the graph can undo
//! an e-stop. Every DDS thread is RustDDS's or this door's own: the
//! control thread never waits for DDS.
//!
//! [`wrench_input`] is a link, not a door: the person's wrench from a ROS
//! 2 force sensor into a latest-sample cell, for a backend to read.

mod control;
mod publisher;
mod qos;
mod rates;
pub mod wrench_input;

use std::sync::Arc;

use rustdds::{DomainParticipant, DomainParticipantBuilder};
use tandem_core::ros2::names::NameError;
use thiserror::Error;

pub use control::{ESTOP, STOP};
pub use publisher::{CMD_VEL, DIAGNOSTICS, TELEMETRY, TF, WRENCH};

use crate::config::Ros2Config;
use crate::live::Live;
use crate::operator::Operator;
use crate::telemetry::Ros2Stats;

/// Why the participant could not start.
#[derive(Debug, Error)]
pub enum Ros2Error {
    /// A topic name breaks ROS 2's rules.
    #[error("ROS 2 name {0}")]
    Name(#[from] NameError),
    /// DDS refused an entity.
    #[error("DDS: {what}: {reason}")]
    Dds {
        /// What was being made.
        what: &'static str,
        /// RustDDS's words.
        reason: String,
    },
    /// The loop has stopped already (no telemetry to publish).
    #[error("the control loop has stopped")]
    Stopped,
    /// The OS refused the publishing thread.
    #[error("starting the ROS 2 thread: {0}")]
    Thread(#[from] std::io::Error),
}

impl Ros2Error {
    fn dds(what: &'static str, e: &impl std::fmt::Debug) -> Self {
        Self::Dds {
            what,
            reason: format!("{e:?}"),
        }
    }
}

/// One topic as announced on DDS.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TopicPlan {
    /// `rt/…`.
    pub dds_topic: String,
    /// `pkg::msg::dds_::Name_`.
    pub dds_type: &'static str,
}

/// What the door is built on.
#[derive(Debug)]
pub struct Pieces {
    /// Every write into the loop (the e-stop and stop topics).
    pub op: Arc<Operator>,
    /// What the loop shows.
    pub live: Arc<Live>,
    /// CLOCK_MONOTONIC (ns) of the loop's t = 0.
    pub epoch_ns: u64,
    /// The door's books (`GET /api/state`'s `ros2`).
    pub books: Arc<Ros2Stats>,
}

/// A running participant.
#[derive(Debug)]
pub struct Ros2Door {
    /// The topics written.
    pub published: Vec<TopicPlan>,
    /// The topics read (empty without control).
    pub subscribed: Vec<TopicPlan>,
    /// The writers' counts.
    pub books: Arc<Ros2Stats>,
}

/// Unix ns of the monotonic time `epoch_ns`.
fn unix_of_monotonic(epoch_ns: u64) -> u64 {
    let unix_now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
    unix_now.saturating_sub(crate::clock::now_ns().saturating_sub(epoch_ns))
}

/// Joins domain `config.domain` and starts publishing; with
/// `config.control`, reads the e-stop and stop topics on the current
/// tokio runtime. Call inside a runtime.
///
/// # Errors
/// DDS refused the participant or an entity, a name breaks ROS 2's rules,
/// or the loop has stopped.
pub fn spawn(config: &Ros2Config, pieces: Pieces) -> Result<Ros2Door, Ros2Error> {
    let Pieces {
        op,
        live,
        epoch_ns,
        books,
    } = pieces;
    let records = live
        .telemetry
        .upgrade()
        .map(|t| t.subscribe())
        .ok_or(Ros2Error::Stopped)?;
    let dp: DomainParticipant = DomainParticipantBuilder::new(config.domain)
        .build()
        .map_err(|e| Ros2Error::dds("joining the domain", &e))?;
    let mut published = Vec::new();
    let writers = publisher::Writers::create(&dp, &config.namespace, &mut published)?;
    let mut subscribed = Vec::new();
    if config.control {
        let readers = control::Readers::create(&dp, &config.namespace, &mut subscribed)?;
        control::spawn(readers, op);
    }
    let feed = publisher::Feed {
        records,
        period_s: live.period_s,
        unix_at_t0_ns: unix_of_monotonic(epoch_ns),
        backend: live.backend.as_str(),
    };
    let _thread = publisher::spawn(writers, feed, books.clone(), dp)?;
    let _ = books.running.set(config.clone());
    Ok(Ros2Door {
        published,
        subscribed,
        books,
    })
}

#[cfg(test)]
mod tests;
