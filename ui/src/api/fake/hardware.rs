//! The fake server's robot side: what the go1 backend's server answers
//! for the pre-flight (`GET /api/preflight`, `POST /api/preflight/override`)
//! and shadow mode (`PUT /api/shadow`), with the server's rules — the
//! Start gate, the override's refusals (422 for a check that passed, no
//! run yet, a bad reason; 409 on the simulator), a refusal to leave
//! shadow the test scripts.

use tandem_core::control::ControlMode;
use tandem_core::protocol::error::ErrorBody;
use tandem_core::protocol::preflight::{OverrideBody, PreflightReply, PreflightReport};
use tandem_core::protocol::shadow::ShadowReply;

use super::{invalid_body, json};
use crate::api::ApiFailure;

/// The robot side's state.
#[derive(Debug, Clone, Default)]
pub(super) struct FakeHardware {
    /// The backend is the robot's (`GET /api/state` says `go1`).
    pub go1: bool,
    /// What each pre-flight run reports.
    pub report: Option<PreflightReport>,
    /// A run has been made.
    pub ran: bool,
    /// A run has passed in this server's life (Start is free from then on).
    pub passed: bool,
    /// The overrides in force.
    pub overrides: Vec<OverrideBody>,
    /// Shadow mode.
    pub shadow: bool,
    /// Why leaving shadow is refused (409), while set.
    pub refuse_leaving: Option<String>,
}

impl FakeHardware {
    /// `GET /api/preflight`'s answer now.
    pub fn reply(&self) -> PreflightReply {
        let report = self.ran.then(|| self.report.clone()).flatten();
        let open = report.as_ref().is_some_and(|r| {
            r.checks
                .iter()
                .any(|c| !c.ok && !self.overrides.iter().any(|o| o.check == c.name))
        });
        PreflightReply {
            required: self.go1,
            start_allowed: !self.go1 || self.passed || (report.is_some() && !open),
            report,
            overrides: self.overrides.clone(),
        }
    }

    /// Runs the pre-flight.
    pub fn run(&mut self) -> String {
        if self.go1 {
            self.ran = true;
            self.passed |= self.report.as_ref().is_some_and(|r| r.ok);
        }
        json(&self.reply())
    }

    /// `POST /api/preflight/override`.
    pub fn override_check(&mut self, o: &OverrideBody) -> Result<String, ApiFailure> {
        if !self.go1 {
            return Err(ApiFailure::from_response(
                409,
                &json(&ErrorBody {
                    error: "the simulator has no pre-flight".into(),
                    field: None,
                    rule: None,
                }),
            ));
        }
        let failed = self
            .ran
            .then_some(self.report.as_ref())
            .flatten()
            .and_then(|r| r.check(&o.check))
            .is_some_and(|c| !c.ok);
        let reason_ok = !o.reason.trim().is_empty()
            && o.reason.chars().count() <= 200
            && !o.reason.chars().any(char::is_control);
        if !failed {
            return Err(ApiFailure::from_response(
                422,
                &invalid_body("check", "names a check the last pre-flight did not pass"),
            ));
        }
        if !reason_ok {
            return Err(ApiFailure::from_response(
                422,
                &invalid_body("reason", "1 to 200 characters, one line"),
            ));
        }
        self.overrides.push(o.clone());
        Ok(json(&self.reply()))
    }

    /// `PUT /api/shadow`.
    pub fn set_shadow(&mut self, to: bool, mode: ControlMode) -> Result<String, ApiFailure> {
        if let (false, true, Some(rule)) = (to, self.shadow, &self.refuse_leaving) {
            return Err(ApiFailure::from_response(
                409,
                &json(&ErrorBody {
                    error: "leaving shadow mode refused".into(),
                    field: None,
                    rule: Some(rule.clone()),
                }),
            ));
        }
        self.shadow = to;
        Ok(json(&ShadowReply {
            shadow: to,
            control: mode,
            t: 0.0,
        }))
    }
}
