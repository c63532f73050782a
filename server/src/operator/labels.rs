//! The labels of the next trials and automation's arming: state beside
//! the loop that decides what a start carries and who may start.
//!
//! Labels hold until changed; a trial takes the ones in force when it
//! starts (the recorder reads the store then), so labels set during a
//! trial label the next one.

use tandem_core::control::{Role, operator_only};
use tandem_core::protocol::control::AutomationReply;
use tandem_core::protocol::trial::TrialLabels;

use super::{Operator, OperatorError};

impl Operator {
    /// The labels now.
    #[must_use]
    pub fn labels(&self) -> TrialLabels {
        self.parts.labels.get()
    }

    /// Sets the labels of the next trials, whole (a label left empty is
    /// empty); answers with the labels stored.
    ///
    /// # Errors
    /// The first label that breaks its rule; nothing changes.
    pub fn set_labels(&self, labels: TrialLabels) -> Result<TrialLabels, OperatorError> {
        labels.validate()?;
        self.parts.labels.set(labels.clone());
        Ok(labels)
    }

    /// Lets a script start the controller on the robot until the next
    /// e-stop press: a person's decision, so refused for a script.
    ///
    /// # Errors
    /// The caller is a script.
    pub fn arm_automation(&self, role: Role) -> Result<AutomationReply, OperatorError> {
        operator_only(role)?;
        self.automation.arm(self.estop_word());
        Ok(self.automation())
    }

    /// Takes automation's arming back (anyone may).
    pub fn disarm_automation(&self) -> AutomationReply {
        self.automation.disarm();
        self.automation()
    }

    /// Whether automation is armed now, and whether this backend needs it.
    #[must_use]
    pub fn automation(&self) -> AutomationReply {
        AutomationReply {
            armed: self.automation.is_armed(self.estop_word()),
            required: self.backend().is_robot(),
        }
    }
}
