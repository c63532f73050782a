//! `POST /api/control/start|stop|estop|reset` (DESIGN §8): the bodies and
//! the one reply all four give.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use crate::control::{ControlMode, EstopPress, EstopSource};
use crate::telemetry::TelemetryRecord;

/// The answer of every control request: the state once the loop applied
/// it, as the tick that showed it says.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ControlReply {
    /// The control state after the request.
    pub control: ControlMode,
    /// Grid time (s) of the tick that showed it.
    pub t: f64,
    /// The latest e-stop press (what a reset must name); `null` before the
    /// first.
    pub estop: Option<EstopPress>,
}

impl From<&TelemetryRecord> for ControlReply {
    fn from(r: &TelemetryRecord) -> Self {
        Self {
            control: r.control,
            t: r.t,
            estop: r.estop,
        }
    }
}

/// Automation's arming (`POST /api/automation/arm|disarm`, and
/// `GET /api/state`'s `automation`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct AutomationReply {
    /// The automation token may start the controller on the robot now:
    /// the operator armed it and no e-stop has been pressed since.
    pub armed: bool,
    /// This backend needs the arming (the robot: `go1`); on the simulator
    /// a script starts unarmed.
    pub required: bool,
}

/// The body of `POST /api/control/reset` (optional unless e-stopped).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ResetBody {
    /// The e-stop press this reset clears (`GET /api/state`'s
    /// `estop.seq`, 1 or more); required while e-stopped.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(range(min = 1))]
    pub estop: Option<u64>,
}

/// The body of `POST /api/control/estop` (optional, never refused: a body
/// the server cannot read still e-stops, source `rest`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EstopBody {
    /// Who pressed: `rest` (default), `dashboard` or `foxglove`
    /// (`signal` is the server's own and read as `rest`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<EstopSource>,
}

/// The body of start and stop: none, or `{}`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EmptyBody {}
