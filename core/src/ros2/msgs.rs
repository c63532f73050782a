//! The standard ROS 2 messages Tandem speaks, as serde structs laid out
//! field for field as their IDL: fixed arrays as Rust arrays, sequences
//! as `Vec`, strings as `String`. A CDR serializer (RustDDS's, little
//! endian) then writes what a ROS 2 node's rmw writes, and a
//! CycloneDDS reader with the standard IDL reads it (a server test holds
//! the bytes to CycloneDDS's own).

use serde::{Deserialize, Serialize};

/// A message type: its ROS 2 name and the DDS type name rmw announces.
pub trait RosMessage {
    /// `pkg/msg/Name`, as `ros2 topic info` shows it.
    const ROS_TYPE: &'static str;
    /// `pkg::msg::dds_::Name_`, the type name on the wire.
    const TYPE_NAME: &'static str;
}

macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $name:literal) => {
        impl RosMessage for $ty {
            const ROS_TYPE: &'static str = concat!($pkg, "/msg/", $name);
            const TYPE_NAME: &'static str = concat!($pkg, "::msg::dds_::", $name, "_");
        }
    };
}

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the Unix
/// epoch (ROS 2's system time).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds within the second, < 10⁹.
    pub nanosec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the Unix epoch (seconds saturate at
    /// `i32::MAX`, in 2038, as ROS 2's own do).
    #[must_use]
    pub fn from_unix_ns(ns: u64) -> Self {
        Self {
            sec: i32::try_from(ns / 1_000_000_000).unwrap_or(i32::MAX),
            // Below 10⁹: fits.
            nanosec: u32::try_from(ns % 1_000_000_000).unwrap_or(0),
        }
    }
}

/// `std_msgs/msg/Header`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was measured.
    pub stamp: Time,
    /// The frame the data is in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// A rotation by `yaw_rad` about z.
    #[must_use]
    pub fn yaw(yaw_rad: f64) -> Self {
        let half = 0.5 * yaw_rad;
        Self {
            x: 0.0,
            y: 0.0,
            z: half.sin(),
            w: half.cos(),
        }
    }
}

/// `geometry_msgs/msg/Wrench`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// N.
    pub force: Vector3,
    /// N·m.
    pub torque: Vector3,
}

/// `geometry_msgs/msg/WrenchStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WrenchStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The wrench.
    pub wrench: Wrench,
}
ros_message!(WrenchStamped, "geometry_msgs", "WrenchStamped");

/// `geometry_msgs/msg/Twist`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// m/s.
    pub linear: Vector3,
    /// rad/s.
    pub angular: Vector3,
}

/// `geometry_msgs/msg/TwistStamped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The twist.
    pub twist: Twist,
}
ros_message!(TwistStamped, "geometry_msgs", "TwistStamped");

/// `geometry_msgs/msg/Transform`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// m.
    pub translation: Vector3,
    /// Unit quaternion.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`: `child_frame_id`'s pose in
/// `header.frame_id`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`, what `/tf` carries.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}
ros_message!(TfMessage, "tf2_msgs", "TFMessage");

/// `diagnostic_msgs/msg/KeyValue`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct KeyValue {
    /// The key.
    pub key: String,
    /// The value, as text.
    pub value: String,
}

/// `diagnostic_msgs/msg/DiagnosticStatus`'s levels (an IDL `octet`).
pub mod level {
    /// OK.
    pub const OK: u8 = 0;
    /// WARN.
    pub const WARN: u8 = 1;
    /// ERROR.
    pub const ERROR: u8 = 2;
    /// STALE.
    pub const STALE: u8 = 3;
}

/// `diagnostic_msgs/msg/DiagnosticStatus`.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// [`level`].
    pub level: u8,
    /// What is reported on.
    pub name: String,
    /// One line.
    pub message: String,
    /// The hardware it is about.
    pub hardware_id: String,
    /// Details.
    pub values: Vec<KeyValue>,
}

/// `diagnostic_msgs/msg/DiagnosticArray`, what `/diagnostics` carries.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Stamp.
    pub header: Header,
    /// One status per part.
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");

/// `std_msgs/msg/String`: the e-stop and stop topics' reason.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StringMsg {
    /// The text.
    pub data: String,
}
ros_message!(StringMsg, "std_msgs", "String");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ros2::names::dds_type;

    #[test]
    fn type_names_are_the_ros_names_mapped() {
        let pairs = [
            (WrenchStamped::ROS_TYPE, WrenchStamped::TYPE_NAME),
            (TwistStamped::ROS_TYPE, TwistStamped::TYPE_NAME),
            (TfMessage::ROS_TYPE, TfMessage::TYPE_NAME),
            (DiagnosticArray::ROS_TYPE, DiagnosticArray::TYPE_NAME),
            (StringMsg::ROS_TYPE, StringMsg::TYPE_NAME),
        ];
        for (ros, dds) in pairs {
            assert_eq!(dds_type(ros).expect(ros), dds);
        }
        assert_eq!(
            WrenchStamped::TYPE_NAME,
            "geometry_msgs::msg::dds_::WrenchStamped_"
        );
        assert_eq!(TfMessage::ROS_TYPE, "tf2_msgs/msg/TFMessage");
        assert_eq!(StringMsg::TYPE_NAME, "std_msgs::msg::dds_::String_");
    }

    #[test]
    fn time_splits_unix_nanoseconds() {
        let t = Time::from_unix_ns(1_766_000_000_123_456_789);
        assert_eq!(t.sec, 1_766_000_000);
        assert_eq!(t.nanosec, 123_456_789);
        assert_eq!(Time::from_unix_ns(u64::MAX).sec, i32::MAX);
    }

    #[test]
    fn yaw_is_a_unit_rotation_about_z() {
        let q = Quaternion::yaw(std::f64::consts::FRAC_PI_2);
        assert!((q.z - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        assert!((q.w - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
        assert!((q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0).abs() < 1e-12);
    }
}
