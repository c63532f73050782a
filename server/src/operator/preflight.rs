//! The pre-flight's part of the operator layer: the Start gate (with the
//! go1 backend a live Start waits until a pre-flight has passed in this
//! server's life, or the operator has overridden each failed check), the
//! runs' filing, and the override, which only the operator's token may
//! make: a script cannot wave a safety check away.

use tandem_core::control::{Role, operator_only};
use tandem_core::protocol::preflight::{OverrideBody, PreflightReply, PreflightReport};

use super::{Operator, OperatorError};
use crate::backend::BackendKind;

impl Operator {
    /// The backend holds Start on the pre-flight (the Go1's and the Go2's,
    /// whose checks exist; a ROS 2 base has none yet).
    #[must_use]
    pub fn preflight_required(&self) -> bool {
        matches!(self.parts.backend, BackendKind::Go1 | BackendKind::Go2)
    }

    /// Whether a Start may go as far as the pre-flight is concerned.
    /// `shadow`: a Start in shadow mode, where the robot is only ever sent
    /// the stand command, is never held.
    ///
    /// # Errors
    /// [`OperatorError::Conflict`] naming the check that holds it.
    pub(super) fn preflight_gate(&self, shadow: bool) -> Result<(), OperatorError> {
        if !self.preflight_required() {
            return Ok(());
        }
        self.parts.preflight.gate(shadow).map_err(|held| {
            OperatorError::conflict(
                format!("start held by the pre-flight check `{}`", held.check),
                held.rule,
            )
        })
    }

    /// Files a pre-flight run and answers what it means for Start.
    #[must_use]
    pub fn file_preflight(&self, report: PreflightReport) -> PreflightReply {
        self.parts.preflight.record(report);
        self.preflight()
    }

    /// The last run and the Start gate around it.
    #[must_use]
    pub fn preflight(&self) -> PreflightReply {
        self.parts.preflight.reply(self.preflight_required())
    }

    /// The operator goes on without a failed check, saying why; the reason
    /// goes into every later trial's events.
    ///
    /// # Errors
    /// A script's token, no pre-flight on this backend, or a check or
    /// reason that breaks its rule.
    pub fn override_preflight(
        &self,
        role: Role,
        body: OverrideBody,
    ) -> Result<PreflightReply, OperatorError> {
        operator_only(role)?;
        if !self.preflight_required() {
            return Err(OperatorError::conflict(
                "no pre-flight to override",
                "the simulator's Start is never held by the pre-flight",
            ));
        }
        self.parts
            .preflight
            .override_check(body)
            .map_err(|held| OperatorError::invalid(&held.check, &held.rule))?;
        Ok(self.preflight())
    }
}
