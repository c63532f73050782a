//! `POST /api/sim/hand` and `POST /api/sim/scenario` (sim backend only).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use crate::sim::{ScenarioKind, ScenarioPatch};

/// The operator's hand: force and moment on the object's end in {B}, like
/// u_h. Missing keys are 0; within ±500 N and ±100 N·m.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HandRequest {
    /// Force along the robot's x axis (N).
    #[serde(default)]
    pub fx: f64,
    /// Force along the robot's y axis (N).
    #[serde(default)]
    pub fy: f64,
    /// Yaw moment about the cup (N·m).
    #[serde(default)]
    pub tau: f64,
}

/// The body of `POST /api/sim/scenario`: the move and any keys of the
/// scenario file (DESIGN §7); the keys left out keep the kind's defaults
/// under the server's `[sim.world]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ScenarioRequest {
    /// Which move.
    pub scenario: ScenarioKind,
    /// The scenario-file keys.
    #[serde(flatten)]
    pub keys: ScenarioPatch,
}

/// Who drives the simulated person now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Person {
    /// The operator's hand (`POST /api/sim/hand`).
    Operator,
    /// The translate script.
    Translate,
    /// The arc script.
    Arc,
}

impl From<ScenarioKind> for Person {
    fn from(kind: ScenarioKind) -> Self {
        match kind {
            ScenarioKind::Translate => Self::Translate,
            ScenarioKind::Arc => Self::Arc,
        }
    }
}

/// The reply of both: accepted, and who the person is now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct SimReply {
    /// Always true.
    pub accepted: bool,
    /// The person now.
    pub person: Person,
}
