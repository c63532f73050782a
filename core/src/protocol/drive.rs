//! `/ws/drive`: the operator's console sends a target at
//! 20–50 Hz while the deadman is held, or a release; the server answers
//! with its limits on connect and names what it refused.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A target, console → server: `{"vx", "vy", "wz", "seq"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DriveTarget {
    /// Forward (m/s) in {B}.
    pub vx: f64,
    /// Left (m/s) in {B}.
    pub vy: f64,
    /// Turn (rad/s), counter-clockwise.
    pub wz: f64,
    /// Increases with every message; an old or repeated one is refused.
    pub seq: u64,
}

/// The deadman let go, console → server: `{"released": true}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DriveRelease {
    /// Always `true`.
    pub released: bool,
}

/// Server → console.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum DriveReply {
    /// On connect: the limits a target must keep and the lease.
    Hello {
        /// |vx|, |vy| at most (m/s).
        v_max_xy: f64,
        /// |wz| at most (rad/s).
        omega_max: f64,
        /// No valid message for this long ends the drive (ms).
        lease_ms: u64,
    },
    /// A message that was dropped (the lease not renewed by it).
    Refused {
        /// Why, in words.
        error: String,
        /// The offending field, if one is to blame.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        field: Option<String>,
    },
}

/// `GET /api/state` → `drive`: manual drive's connection and counters.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct DriveReport {
    /// A console holds the drive connection.
    pub held: bool,
    /// Valid targets passed to the loop, since start.
    pub accepted: u64,
    /// Messages refused (not a number, out of range, malformed, `seq`
    /// not increasing), since start.
    pub refused: u64,
    /// Second drive connections refused, since start.
    pub refused_connections: u64,
    /// Holders closed for sending nothing valid for `drive.slot_idle_ms`,
    /// since start.
    pub slot_timeouts: u64,
    /// The limits: |vx|, |vy| (m/s).
    pub v_max_xy: f64,
    /// |wz| (rad/s).
    pub omega_max: f64,
    /// The lease (ms).
    pub lease_ms: u64,
}
