//! The parameter patch: the set the control loop applied, as it
//! published it, is the only base (DESIGN §8 "one owner per state": the
//! loop owns the parameters in force; `crate::control::AppliedParams`).

use tandem_core::params::{Params, ParamsPatch};

use super::{Operator, OperatorError};
use crate::control::{ControlCommand, Outcome};

impl Operator {
    /// The parameters the loop has applied, as it published them.
    #[must_use]
    pub fn params(&self) -> Params {
        self.board().applied_params().params
    }

    /// A partial update: all of it or none (the whole set validated, the
    /// field and rule named). A valid change reaches the loop at its next
    /// tick, the admittance state kept; the answer comes once a record
    /// shows it applied, with the set the loop published as applied. If
    /// the loop does not take it in time it is withdrawn and never applied
    /// later. A patch that changes nothing is answered with the set in
    /// force and not sent. Patches are serialised, so each builds on the
    /// set the loop applied last; the recorder hears of the change from
    /// the telemetry pump, in the loop's order.
    ///
    /// # Errors
    /// A broken rule, the loop refusing or not taking it in time.
    pub async fn patch_params(&self, patch: &ParamsPatch) -> Result<Params, OperatorError> {
        let _one_at_a_time = self.patch_lock.lock().await;
        let current = self.params();
        let next = current.patched(patch);
        next.validate()?;
        // A change to nothing is answered, not sent: the loop would apply
        // it and the trial file record it, so a script re-sending its set
        // grew trial.json with every patch.
        if next == current {
            return Ok(current);
        }
        let mut cmd = self
            .parts
            .inbox
            .send(|seq| ControlCommand::Params { seq, params: next })?;
        match self.confirm(&mut cmd).await {
            Ok(_) => {}
            Err(Outcome::Withdrawn) => {
                return Err(OperatorError::Unavailable {
                    message: "the control loop did not take the change in time; it was withdrawn and nothing changed",
                });
            }
            Err(Outcome::ParamsRefused) => {
                return Err(OperatorError::conflict(
                    "the control loop refused the parameter set",
                    "a parameter set must validate as a whole",
                ));
            }
            Err(_) => {
                return Err(OperatorError::Unavailable {
                    message: "the control loop did not confirm the change in time",
                });
            }
        }
        // The pump publishes a set before the records that carry its
        // number, so the acknowledging record's set is on the board already.
        let published = self.board().applied_params();
        if published.seq < cmd.seq {
            return Err(OperatorError::Unavailable {
                message: "the control loop applied the change, but its published set lags; GET /api/params shortly",
            });
        }
        Ok(published.params)
    }
}
