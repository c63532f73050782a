//! `PUT /api/shadow` (and the Foxglove port's `/tandem/shadow`): enter
//! or leave shadow mode, in which the controller runs on the live sensor
//! and robot state but the robot is sent only the stand command
//! (`crate::control::shadow_change` holds the rules).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use crate::control::ControlMode;
use crate::telemetry::TelemetryRecord;

/// The body of `PUT /api/shadow`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShadowBody {
    /// `true`: compute, record and show the controller's commands but send
    /// the robot only the stand command; `false`: live (refused while a
    /// link is not ok, the robot does not stand still, or the controller
    /// commands motion).
    pub shadow: bool,
}

/// The answer of `PUT /api/shadow`: shadow mode as the tick that applied
/// the request shows it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ShadowReply {
    /// Shadow mode in force now.
    pub shadow: bool,
    /// The control state.
    pub control: ControlMode,
    /// Grid time (s) of the tick that showed it.
    pub t: f64,
}

impl From<&TelemetryRecord> for ShadowReply {
    fn from(r: &TelemetryRecord) -> Self {
        Self {
            shadow: r.shadow,
            control: r.control,
            t: r.t,
        }
    }
}
