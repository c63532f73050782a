//! Tandem as a ROS 2 participant, the pure half: ROS 2's names on DDS and
//! the rules they follow ([`names`]), the standard messages Tandem speaks
//! ([`msgs`]), its own record as `tandem_msgs/msg/Telemetry`
//! ([`telemetry_msg`]), and the loop's record turned into each
//! ([`from_record`]); a mobile base's odometry and command ([`nav`]).
//! The DDS participant lives in the server
//! (`tandem_server::ros2`, docs/ros2.md).

pub mod from_record;
pub mod msgs;
pub mod names;
pub mod nav;
pub mod telemetry_msg;
