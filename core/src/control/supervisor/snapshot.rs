//! The supervisor's whole state between ticks, and a supervisor resumed
//! from it: what a trial's replay starts from.

use serde::{Deserialize, Serialize};

use super::{Supervisor, SupervisorConfig};
use crate::admittance::{Controller, ControllerState};
use crate::control::{ControlMode, EstopPress};
use crate::params::{ParamError, Params};

/// The supervisor's whole state between ticks, without its parameters and
/// settings: a trial's replay resumes from the one before its first tick
///. With the parameters and the [`SupervisorConfig`] it is all
/// a tick depends on besides its input.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SupervisorSnapshot {
    /// The state.
    pub mode: ControlMode,
    /// The detachment latch.
    pub detached: bool,
    /// The latest e-stop press applied.
    pub latest_estop: Option<EstopPress>,
    /// The controller's v, E and pose.
    pub controller: ControllerState,
    /// The last tick's u_h, which a start is judged on (zero in
    /// snapshots written before the start guard).
    #[serde(default)]
    pub held_u_h: [f64; 3],
    /// The rest of what a tick reads: the predictive barrier's predictor
    /// and the adaptive mode's estimator ([`ControllerWhole`]). Absent in
    /// files written before they were carried: at rest, which such a
    /// trial's start only had after a reset (the replay says so).
    #[serde(default)]
    pub estimators: Estimators,
}

/// The predictive barrier's predictor (lag model, held sample, the
/// person's yaw-rate estimate) and the adaptive mode's online estimate of
/// ŝ, b̂. Both run in every mode (a live switch finds them warm), so both
/// are part of every tick's state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Estimators {
    /// The predictor.
    pub predictor: crate::barrier::predictive::BapPredictor,
    /// The online estimate.
    pub rls: crate::barrier::rls::BapRls,
}

/// Everything a controller carries between ticks: its v, E and pose and
/// its estimators, only ever saved and restored together, so a
/// predictor that disagrees with the pose it resumes from cannot be made.
pub type ControllerWhole = (ControllerState, Estimators);

impl Supervisor {
    /// A supervisor resumed from `snapshot` (taken with
    /// [`Supervisor::snapshot`]): it ticks on exactly as the one it was
    /// taken from.
    ///
    /// # Errors
    /// The first parameter that breaks its rule.
    pub fn resume(
        params: Params,
        config: SupervisorConfig,
        snapshot: &SupervisorSnapshot,
    ) -> Result<Self, ParamError> {
        let mut controller = Controller::new(params)?;
        controller.restore(&(snapshot.controller, snapshot.estimators));
        Ok(Self {
            controller,
            mode: snapshot.mode,
            config,
            detached: snapshot.detached,
            latest_estop: snapshot.latest_estop,
            held_u_h: snapshot.held_u_h,
        })
    }

    /// The whole state between ticks.
    #[must_use]
    pub fn snapshot(&self) -> SupervisorSnapshot {
        SupervisorSnapshot {
            mode: self.mode,
            detached: self.detached,
            latest_estop: self.latest_estop,
            controller: *self.controller.state(),
            held_u_h: self.held_u_h,
            estimators: self.controller.whole().1,
        }
    }
}
