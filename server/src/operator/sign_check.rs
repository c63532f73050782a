//! The sign check's part of the operator layer: who may run it and when.
//! It runs only in a shadow trial (the loop running, the robot sent the
//! stand command), so the person's pushes move nothing but the would-be
//! velocity; and only the operator's token starts or cancels it, as only
//! the operator can override it: a script cannot stand in for the person
//! at the object.

use std::sync::Arc;

use tandem_core::control::{ControlMode, LinkStatus, Role, operator_only};
use tandem_core::protocol::sign_check::SignCheckReply;

use super::{Operator, OperatorError};
use crate::live::Live;
use crate::sign_check::drive;

/// The rule a sign check outside a shadow trial breaks.
const NEEDS_SHADOW_TRIAL: &str = "the sign check runs in a shadow trial, where the robot only stands: enter shadow mode (PUT /api/shadow) and start the controller, then run it";

impl Operator {
    /// Where the sign check stands, and the Start gate after it.
    #[must_use]
    pub fn sign_check(&self) -> SignCheckReply {
        let gate = self.preflight();
        SignCheckReply {
            start_allowed: gate.start_allowed,
            held: gate.held,
            ..self.sign_check.reply()
        }
    }

    /// Starts the guided sign check on the loop's records.
    ///
    /// # Errors
    /// The automation token; the loop not running a shadow trial with both
    /// links ok; a sign check already running; the telemetry ended.
    pub fn start_sign_check(
        &self,
        role: Role,
        live: &Live,
    ) -> Result<SignCheckReply, OperatorError> {
        operator_only(role)?;
        let latest = self.board().latest();
        let Some(r) = latest.filter(|r| r.shadow && r.control == ControlMode::Running) else {
            let now = latest.map_or("starting", |r| {
                if r.shadow { r.control.as_str() } else { "live" }
            });
            return Err(OperatorError::conflict(
                format!("cannot run the sign check while {now}"),
                NEEDS_SHADOW_TRIAL,
            ));
        };
        if r.robot_link != LinkStatus::Ok || r.sensor_link != LinkStatus::Ok {
            return Err(OperatorError::conflict(
                format!(
                    "cannot run the sign check: links.robot is {}, links.sensor is {}",
                    r.robot_link.as_str(),
                    r.sensor_link.as_str()
                ),
                "the sign check reads the live sensor: both links must be ok",
            ));
        }
        let records = live
            .telemetry
            .upgrade()
            .ok_or(OperatorError::Unavailable {
                message: "the telemetry stream has ended",
            })?
            .subscribe();
        let generation = self.sign_check.begin().ok_or_else(|| {
            OperatorError::conflict(
                "a sign check is running",
                "one sign check at a time: follow its prompts, or cancel it (DELETE /api/sign-check)",
            )
        })?;
        let _task = live.streaming.spawn(drive(
            Arc::clone(&self.sign_check),
            generation,
            records,
            Arc::clone(&self.parts.preflight),
        ));
        Ok(self.sign_check())
    }

    /// Ends the running sign check, judging nothing.
    ///
    /// # Errors
    /// The automation token, or none running.
    pub fn cancel_sign_check(&self, role: Role) -> Result<SignCheckReply, OperatorError> {
        operator_only(role)?;
        if self.sign_check.cancel("cancelled by the operator") {
            Ok(self.sign_check())
        } else {
            Err(OperatorError::conflict(
                "no sign check is running",
                "only a running sign check can be cancelled",
            ))
        }
    }
}
