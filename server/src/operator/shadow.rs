//! Shadow mode, entered and left: the controller runs on the live sensor
//! and robot state, its commands are computed, recorded and shown, and
//! the robot is sent only the stand command. The loop owns the flag and
//! judges each change against the tick it applies it before
//! (`tandem_core::control::shadow_change`); this layer adds who may ask
//! and answers with the tick that shows the change.
//!
//! Leaving for live is a person's act (the operator's token): a script
//! may put the robot in shadow, never take it out. Shadow changes and
//! starts take one lock, so a start knows whether it starts in shadow
//! ([`Operator::in_shadow`]) and no change slips in between its check and
//! the loop's verdict.

use tandem_core::control::{ControlMode, Refusal, Role, operator_only};
use tandem_core::protocol::shadow::ShadowReply;

use super::{Operator, OperatorError};
use crate::control::{ControlCommand, Outcome};

fn verb(shadow: bool) -> &'static str {
    if shadow { "enter" } else { "leave" }
}

impl Operator {
    /// Enters (`shadow` true) or leaves shadow mode. Asking for the mode in
    /// force is answered with it, changing nothing.
    ///
    /// # Errors
    /// Leaving with the automation token; the loop's rules (a link not
    /// ok, the robot not standing still, the controller commanding
    /// motion); the loop not confirming in time. Nothing changes then.
    pub async fn set_shadow(&self, role: Role, shadow: bool) -> Result<ShadowReply, OperatorError> {
        if !shadow {
            operator_only(role)?;
        }
        let _one_at_a_time = self.shadow_lock.lock().await;
        let mut cmd = self
            .parts
            .inbox
            .send(|seq| ControlCommand::Shadow { seq, shadow })?;
        match self.confirm(&mut cmd).await {
            Ok(record) => Ok(ShadowReply::from(&record)),
            Err(Outcome::Refused(refusal)) => Err(self.shadow_refused(shadow, refusal)),
            Err(Outcome::Withdrawn) => Err(OperatorError::Unavailable {
                message: "the control loop did not take the request in time; it was withdrawn and changed nothing",
            }),
            Err(_) => Err(OperatorError::Unavailable {
                message: "the control loop did not confirm the request in time",
            }),
        }
    }

    /// Whether the loop's latest tick ran in shadow mode. A start reads it
    /// under the shadow lock (`start`), so the answer holds until the
    /// loop's verdict on the start: a start in shadow moves nothing.
    #[must_use]
    pub fn in_shadow(&self) -> bool {
        self.board().latest().is_some_and(|r| r.shadow)
    }

    /// The loop's refusal, with what the latest tick showed.
    fn shadow_refused(&self, shadow: bool, refusal: Refusal) -> OperatorError {
        let latest = self.board().latest();
        let mode = latest.map_or(ControlMode::Idle, |r| r.control);
        let mut message = format!(
            "cannot {} shadow mode while {}",
            verb(shadow),
            mode.as_str()
        );
        if let (Refusal::ShadowLinkNotOk, Some(r)) = (refusal, latest) {
            message.push_str(&format!(
                ": links.robot is {}, links.sensor is {}",
                r.robot_link.as_str(),
                r.sensor_link.as_str()
            ));
        }
        OperatorError::conflict(message, refusal.rule())
    }
}
