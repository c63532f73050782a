//! The Go2's sport-service messages as Unitree's SDK2 defines them
//! (`unitree_api/msg/Request_.idl`, `Response_.idl`,
//! `unitree_go/msg/SportModeState_.idl`), field for field and in order, so
//! that a CDR encoder (XCDR1, little endian: what CycloneDDS and RustDDS
//! send by default) lays them out byte for byte as the SDK does. Fixed
//! IDL arrays are Rust arrays (no length on the wire); IDL sequences are
//! `Vec` (a u32 length first); strings carry their length and a NUL.
//!
//! The type names on the wire are the IDL's scoped names with `::`.

use serde::{Deserialize, Serialize};

/// `unitree_api::msg::dds_::RequestIdentity_`: who asks and for what.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RequestIdentity {
    /// The request's id; the SDK uses a monotonic nanosecond clock, and a
    /// reply carries it back.
    pub id: i64,
    /// The api id ([`super::sport::ApiId`]).
    pub api_id: i64,
}

/// `unitree_api::msg::dds_::RequestLease_`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RequestLease {
    /// 0: no lease (the sport service takes requests without one).
    pub id: i64,
}

/// `unitree_api::msg::dds_::RequestPolicy_`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RequestPolicy {
    /// 0: normal; > 0 goes to the server's priority queue.
    pub priority: i32,
    /// No reply wanted (the SDK sends `Move` so).
    pub noreply: bool,
}

/// `unitree_api::msg::dds_::RequestHeader_`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct RequestHeader {
    /// Id and api id.
    pub identity: RequestIdentity,
    /// Lease.
    pub lease: RequestLease,
    /// Priority and reply policy.
    pub policy: RequestPolicy,
}

/// `unitree_api::msg::dds_::Request_` on `rt/api/sport/request`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Request {
    /// Header.
    pub header: RequestHeader,
    /// The api's parameter, JSON text (`{}` when it takes none).
    pub parameter: String,
    /// Binary payload (unused by the sport service).
    pub binary: Vec<u8>,
}

impl Request {
    /// The IDL's scoped type name.
    pub const TYPE_NAME: &'static str = "unitree_api::msg::dds_::Request_";
}

/// `unitree_api::msg::dds_::ResponseStatus_`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ResponseStatus {
    /// 0: success; else an SDK error code ([`super::sport::error_text`]).
    pub code: i32,
}

/// `unitree_api::msg::dds_::ResponseHeader_`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ResponseHeader {
    /// The request's identity, echoed.
    pub identity: RequestIdentity,
    /// The outcome.
    pub status: ResponseStatus,
}

/// `unitree_api::msg::dds_::Response_` on `rt/api/sport/response`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Response {
    /// Header.
    pub header: ResponseHeader,
    /// The answer's data, JSON text or a plain string (the api version).
    pub data: String,
    /// Binary payload.
    pub binary: Vec<u8>,
}

impl Response {
    /// The IDL's scoped type name.
    pub const TYPE_NAME: &'static str = "unitree_api::msg::dds_::Response_";
}

/// `unitree_go::msg::dds_::TimeSpec_`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TimeSpec {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds.
    pub nanosec: u32,
}

/// `unitree_go::msg::dds_::IMUState_`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ImuState {
    /// w, x, y, z.
    pub quaternion: [f32; 4],
    /// rad/s.
    pub gyroscope: [f32; 3],
    /// m/s².
    pub accelerometer: [f32; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f32; 3],
    /// °C.
    pub temperature: u8,
}

/// `unitree_go::msg::dds_::PathPoint_`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PathPoint {
    /// s.
    pub t_from_start: f32,
    /// m.
    pub x: f32,
    /// m.
    pub y: f32,
    /// rad.
    pub yaw: f32,
    /// m/s.
    pub vx: f32,
    /// m/s.
    pub vy: f32,
    /// rad/s.
    pub vyaw: f32,
}

/// `unitree_go::msg::dds_::SportModeState_` on `rt/sportmodestate`: the
/// sport service's view of the robot (516 bytes of CDR).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SportModeState {
    /// The robot's clock at the sample.
    pub stamp: TimeSpec,
    /// 0: none; else the sport service's error.
    pub error_code: u32,
    /// IMU.
    pub imu_state: ImuState,
    /// The sport mode ([`super::sport::Mode`]).
    pub mode: u8,
    /// Progress of a motion in course.
    pub progress: f32,
    /// Gait.
    pub gait_type: u8,
    /// m.
    pub foot_raise_height: f32,
    /// Odometry position x, y, z (m) in the odometry frame.
    pub position: [f32; 3],
    /// m.
    pub body_height: f32,
    /// Body velocity v_x, v_y, v_z (m/s).
    pub velocity: [f32; 3],
    /// Yaw rate (rad/s).
    pub yaw_speed: f32,
    /// m.
    pub range_obstacle: [f32; 4],
    /// Raw foot forces.
    pub foot_force: [i16; 4],
    /// m, body frame, 4 × (x, y, z).
    pub foot_position_body: [f32; 12],
    /// m/s, body frame.
    pub foot_speed_body: [f32; 12],
    /// The planned path.
    pub path_point: [PathPoint; 10],
}

impl SportModeState {
    /// The IDL's scoped type name.
    pub const TYPE_NAME: &'static str = "unitree_go::msg::dds_::SportModeState_";
}
