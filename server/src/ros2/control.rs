//! The e-stop and stop topics, read only with `--ros2-control` (without
//! it, [`Readers`] is never made: no reader, nothing matched, nothing
//! read). Each message on `estop` presses the e-stop with source `ros2`
//! at once, through the operator layer, whatever it carries; each on
//! `stop` asks the operator layer for the ramped stop, which the
//! transition table refuses while e-stopped. There is no reset and no
//! start: nothing on a ROS 2 graph can undo an e-stop or move the robot.
//!
//! Topics, not services: a ROS 2 service on DDS carries rmw's request
//! header (the client's GUID and sequence number), which Fast DDS puts in
//! the inline QoS and CycloneDDS in the payload, so no one encoding serves
//! every rmw; a topic of `std_msgs/msg/String` is the same on all of them
//! and `ros2 topic pub` can send it. The string is the reason, logged.

use std::sync::Arc;

use futures_util::StreamExt;
use rustdds::no_key::DataReader;
use rustdds::{CDRDeserializerAdapter, DomainParticipant, TopicKind};
use tandem_core::control::{EstopSource, Role};
use tandem_core::ros2::msgs::{RosMessage, StringMsg};
use tandem_core::ros2::names::dds_topic;

use super::{Ros2Error, TopicPlan, qos};
use crate::operator::Operator;

/// The e-stop topic (relative: under the namespace).
pub const ESTOP: &str = "estop";
/// The stop topic.
pub const STOP: &str = "stop";

/// The longest reason logged (characters).
const REASON_CHARS: usize = 120;

type Reader = DataReader<StringMsg, CDRDeserializerAdapter<StringMsg>>;

/// The two readers.
pub struct Readers {
    estop: Reader,
    stop: Reader,
}

fn reader(
    dp: &DomainParticipant,
    subscriber: &rustdds::Subscriber,
    namespace: &str,
    name: &str,
    plan: &mut Vec<TopicPlan>,
) -> Result<Reader, Ros2Error> {
    let qos = qos::reliable(qos::DEFAULT_DEPTH);
    let topic_name = dds_topic(namespace, name)?;
    let topic = dp
        .create_topic(
            topic_name.clone(),
            StringMsg::TYPE_NAME.to_owned(),
            &qos,
            TopicKind::NoKey,
        )
        .map_err(|e| Ros2Error::dds("creating a topic", &e))?;
    let r = subscriber
        .create_datareader_no_key_cdr::<StringMsg>(&topic, Some(qos))
        .map_err(|e| Ros2Error::dds("creating a reader", &e))?;
    plan.push(TopicPlan {
        dds_topic: topic_name,
        dds_type: StringMsg::TYPE_NAME,
    });
    Ok(r)
}

impl Readers {
    /// Creates the readers under `namespace`, adding each to `plan`.
    ///
    /// # Errors
    /// DDS refused an entity, or a name breaks ROS 2's rules.
    pub fn create(
        dp: &DomainParticipant,
        namespace: &str,
        plan: &mut Vec<TopicPlan>,
    ) -> Result<Self, Ros2Error> {
        let subscriber = dp
            .create_subscriber(&qos::reliable(qos::DEFAULT_DEPTH))
            .map_err(|e| Ros2Error::dds("creating the subscriber", &e))?;
        Ok(Self {
            estop: reader(dp, &subscriber, namespace, ESTOP, plan)?,
            stop: reader(dp, &subscriber, namespace, STOP, plan)?,
        })
    }
}

/// The reason as one printable line of bounded length.
fn reason(text: &str) -> String {
    text.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .take(REASON_CHARS)
        .collect()
}

/// Reads both topics on the current runtime until the process ends.
pub fn spawn(readers: Readers, op: Arc<Operator>) {
    let Readers { estop, stop } = readers;
    let estop_op = op.clone();
    tokio::spawn(async move {
        let mut samples = estop.async_sample_stream();
        while let Some(sample) = samples.next().await {
            let Ok(sample) = sample else {
                tracing::warn!("ROS 2 e-stop topic: a sample could not be read");
                continue;
            };
            // Pressed before anything else is looked at.
            let press = estop_op.press_estop(EstopSource::Ros2);
            let why = reason(&sample.into_value().data);
            tracing::warn!(seq = press.seq, reason = %why, "e-stop pressed from ROS 2");
            if let Err(e) = estop_op.confirm_estop(press).await {
                tracing::error!("ROS 2 e-stop {}: {e}", press.seq);
            }
        }
    });
    tokio::spawn(async move {
        let mut samples = stop.async_sample_stream();
        while let Some(sample) = samples.next().await {
            let Ok(sample) = sample else {
                tracing::warn!("ROS 2 stop topic: a sample could not be read");
                continue;
            };
            let why = reason(&sample.into_value().data);
            match op.stop(Role::Operator).await {
                Ok(_) => tracing::info!(reason = %why, "stop from ROS 2"),
                Err(e) => tracing::warn!(reason = %why, "stop from ROS 2 refused: {e}"),
            }
        }
    });
}
