//! The simulated person (sim backend only): the operator's hand, and the
//! scripted scenarios started live. They move the simulated robot through
//! the controller, so they are the operator's writes like any other.

use tandem_core::protocol::sim::{HandRequest, Person, SimReply};
use tandem_core::sim::{HandInput, Scenario, ScenarioKind, ScenarioPatch};

use super::{Operator, OperatorError};
use crate::backend::sim::{SimCommand, SimHandle};

/// Largest hand force the operator may apply (N).
pub const HAND_FORCE_MAX_N: f64 = 500.0;
/// Largest hand moment (N·m).
pub const HAND_TORQUE_MAX_NM: f64 = 100.0;

impl Operator {
    /// Refused off the sim backend: a door checks it before it reads a
    /// body, so a request for a simulated person on the robot is told
    /// that first, whatever its body says.
    ///
    /// # Errors
    /// Not the sim backend.
    pub fn sim_backend(&self) -> Result<(), OperatorError> {
        self.sim().map(|_| ())
    }

    fn sim(&self) -> Result<&SimHandle, OperatorError> {
        self.parts.sim.as_ref().ok_or_else(|| {
            OperatorError::conflict(
                format!(
                    "the {} backend has no simulated person",
                    self.backend().as_str()
                ),
                "only with --backend sim",
            )
        })
    }

    fn send_sim(handle: &SimHandle, command: SimCommand) -> Result<(), OperatorError> {
        if handle.send(command) {
            Ok(())
        } else {
            Err(OperatorError::Unavailable {
                message: "the simulator is busy: try again",
            })
        }
    }

    /// Sets the operator's hand (it falls back to zero unless refreshed
    /// within the hand timeout, 500 ms by default).
    ///
    /// # Errors
    /// Not the sim backend, a force or moment not finite or beyond its
    /// limit, or the simulator busy.
    pub fn hand(&self, req: &HandRequest) -> Result<SimReply, OperatorError> {
        let handle = self.sim()?;
        let force = "must be finite and within ±500 N";
        for (field, v, max, rule) in [
            ("fx", req.fx, HAND_FORCE_MAX_N, force),
            ("fy", req.fy, HAND_FORCE_MAX_N, force),
            (
                "tau",
                req.tau,
                HAND_TORQUE_MAX_NM,
                "must be finite and within ±100 N·m",
            ),
        ] {
            if !(v.is_finite() && v.abs() <= max) {
                return Err(OperatorError::invalid(field, rule));
            }
        }
        Self::send_sim(
            handle,
            SimCommand::Hand(HandInput {
                fx_n: req.fx,
                fy_n: req.fy,
                tau_nm: req.tau,
            }),
        )?;
        Ok(SimReply {
            accepted: true,
            person: Person::Operator,
        })
    }

    /// Starts a scripted person now: the kind's defaults, then the
    /// server's `[sim.world]` keys, then `patch`. The simulated world
    /// restarts with the scenario (robot at the origin, object attached,
    /// script at t = 0); the controller's state is untouched (reset and
    /// start it for a clean run).
    ///
    /// # Errors
    /// Not the sim backend, a key breaking its rule, or the simulator busy.
    pub fn scenario(
        &self,
        kind: ScenarioKind,
        patch: &ScenarioPatch,
    ) -> Result<SimReply, OperatorError> {
        let handle = self.sim()?;
        let scenario = Scenario::new(kind)
            .patched(&self.parts.sim_world)
            .patched(patch);
        scenario
            .validate()
            .map_err(|e| OperatorError::invalid(e.field, e.rule))?;
        Self::send_sim(handle, SimCommand::Scenario(scenario))?;
        // The next trials record the scenario their person follows.
        if let (Some(recorder), Ok(value)) = (&self.parts.recorder, serde_json::to_value(scenario))
        {
            recorder.scenario(value);
        }
        Ok(SimReply {
            accepted: true,
            person: scenario.kind.into(),
        })
    }
}

impl Operator {
    /// The simulated person now (`GET /api/state`'s `sim`); `None` off the
    /// sim backend.
    #[must_use]
    pub fn sim_report(&self) -> Option<tandem_core::protocol::state::SimReport> {
        self.parts.sim.as_ref().map(SimHandle::report)
    }
}
