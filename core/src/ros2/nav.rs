//! The messages of a ROS 2 mobile base that Tandem drives with
//! `--backend ros2`: `nav_msgs/msg/Odometry` (what the base reports) and
//! `geometry_msgs/msg/Twist` (what it is told, in `msgs`). Laid out as
//! their IDL, as `msgs` is; the 6 × 6 covariances are fixed arrays of 36
//! doubles, which serde's derive does not cover past 32, so
//! [`Covariance`] writes them as a 36-tuple (no length on the wire).

use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::msgs::{Header, Quaternion, RosMessage, Twist};

/// `geometry_msgs/msg/Point`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// m.
    pub z: f64,
}

/// `geometry_msgs/msg/Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// m.
    pub position: Point,
    /// Unit quaternion.
    pub orientation: Quaternion,
}

impl Default for Pose {
    fn default() -> Self {
        Self {
            position: Point::default(),
            orientation: Quaternion::yaw(0.0),
        }
    }
}

/// A row-major 6 × 6 covariance, `double[36]` in the IDL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Covariance(pub [f64; 36]);

impl Default for Covariance {
    fn default() -> Self {
        Self([0.0; 36])
    }
}

impl Serialize for Covariance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for x in &self.0 {
            t.serialize_element(x)?;
        }
        t.end()
    }
}

struct CovarianceVisitor;

impl<'de> Visitor<'de> for CovarianceVisitor {
    type Value = Covariance;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("36 doubles")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Covariance, A::Error> {
        let mut out = [0.0; 36];
        for (i, slot) in out.iter_mut().enumerate() {
            *slot = seq
                .next_element()?
                .ok_or_else(|| de::Error::invalid_length(i, &self))?;
        }
        Ok(Covariance(out))
    }
}

impl<'de> Deserialize<'de> for Covariance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_tuple(36, CovarianceVisitor)
    }
}

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The twist.
    pub twist: Twist,
    /// Its covariance.
    pub covariance: Covariance,
}

/// `nav_msgs/msg/Odometry`: the pose in `header.frame_id` (the odometry
/// frame), the twist in `child_frame_id` (the base's body frame).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the pose's frame.
    pub header: Header,
    /// The twist's frame.
    pub child_frame_id: String,
    /// Pose.
    pub pose: PoseWithCovariance,
    /// Body velocity.
    pub twist: TwistWithCovariance,
}

impl RosMessage for Odometry {
    const ROS_TYPE: &'static str = "nav_msgs/msg/Odometry";
    const TYPE_NAME: &'static str = "nav_msgs::msg::dds_::Odometry_";
}

impl RosMessage for Twist {
    const ROS_TYPE: &'static str = "geometry_msgs/msg/Twist";
    const TYPE_NAME: &'static str = "geometry_msgs::msg::dds_::Twist_";
}

impl Odometry {
    /// The pose's yaw (rad) from its quaternion (ZYX), for a base on the
    /// floor.
    #[must_use]
    pub fn yaw(&self) -> f64 {
        let q = self.pose.pose.orientation;
        (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_reads_back_and_covariance_round_trips() {
        let mut o = Odometry::default();
        o.pose.pose.orientation = Quaternion::yaw(0.7);
        assert!((o.yaw() - 0.7).abs() < 1e-12);
        o.pose.covariance.0[35] = 4.5;
        let json = serde_json::to_string(&o).expect("serialises");
        let back: Odometry = serde_json::from_str(&json).expect("reads");
        assert_eq!(back, o);
        assert_eq!(Odometry::TYPE_NAME, "nav_msgs::msg::dds_::Odometry_");
    }
}
