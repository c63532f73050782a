//! The QoS of each topic, ROS 2's standard profiles as rclcpp's
//! `SensorDataQoS` and default `QoS(depth)` spell them: sensor data best
//! effort (a late sample is worth less than the next one), commands and
//! state reliable. All volatile: a late joiner gets what comes next, not
//! history (ROS 2's default; `/tf_static` would be transient local, and
//! Tandem has no static frame to latch).

use rustdds::policy::{Durability, History, Reliability};
use rustdds::{QosPolicies, QosPolicyBuilder};

/// Samples a sensor-data writer keeps (rclcpp's `SensorDataQoS`: 5).
pub const SENSOR_DEPTH: i32 = 5;
/// Samples a state or command writer keeps (rclcpp's default: 10).
pub const DEFAULT_DEPTH: i32 = 10;
/// Samples the `/tf` writer keeps (tf2_ros's broadcaster: 100).
pub const TF_DEPTH: i32 = 100;

/// Best effort, keep last [`SENSOR_DEPTH`], volatile.
#[must_use]
pub fn sensor_data() -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::BestEffort)
        .history(History::KeepLast {
            depth: SENSOR_DEPTH,
        })
        .durability(Durability::Volatile)
        .build()
}

/// Reliable, keep last `depth`, volatile. A write never waits long for a
/// slow reader: the history is keep-last, and the blocking bound is
/// short (the writer's thread must keep up with the loop's records).
#[must_use]
pub fn reliable(depth: i32) -> QosPolicies {
    QosPolicyBuilder::new()
        .reliability(Reliability::Reliable {
            max_blocking_time: rustdds::Duration::from_millis(10),
        })
        .history(History::KeepLast { depth })
        .durability(Durability::Volatile)
        .build()
}
