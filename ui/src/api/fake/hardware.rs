//! The fake server's robot side: what the go1 backend's server answers
//! for the pre-flight (`GET /api/preflight`, `POST /api/preflight/override`)
//! and shadow mode (`PUT /api/shadow`), with the server's rules — the
//! Start gate, the override's refusals (422 for a check that passed, no
//! run yet, a bad reason; 409 on the simulator), a refusal to leave
//! shadow the test scripts, and the sign check (`/api/sign-check`): 409
//! outside shadow mode, one step per read, then the scripted verdict,
//! which the Start gate reads as the server's does.

use tandem_core::control::ControlMode;
use tandem_core::protocol::error::ErrorBody;
use tandem_core::protocol::preflight::{OverrideBody, PreflightReply, PreflightReport};
use tandem_core::protocol::shadow::ShadowReply;
use tandem_core::protocol::sign_check::{SignCheckPhase, SignCheckReply, SignStep};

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
    /// What a sign check ends with (`None`: all passed).
    pub sign_result: Option<PreflightReport>,
    /// The sign check: the step running (1…4), or `None`.
    pub sign_step: Option<u32>,
    /// The last finished sign check's report.
    pub sign_report: Option<PreflightReport>,
    /// A sign check has passed in this server's life.
    pub sign_passed: bool,
    /// The last one was cancelled.
    pub sign_aborted: bool,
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
        let preflight_ok = self.passed || (report.is_some() && !open);
        let waived = |name: &str| self.overrides.iter().any(|o| o.check == name);
        let sign_ok = self.sign_passed
            || waived("sign_check")
            || self
                .sign_report
                .as_ref()
                .is_some_and(|r| r.checks.iter().all(|c| c.ok || waived(&c.name)));
        // The server's words, naming the first check that holds Start.
        let first_open = |r: &PreflightReport| {
            r.checks
                .iter()
                .find(|c| !c.ok && !waived(&c.name))
                .map(|c| c.name.clone())
        };
        let held = if !self.go1 || (preflight_ok && sign_ok) {
            None
        } else if !preflight_ok {
            Some(match report.as_ref().and_then(first_open) {
                Some(name) => format!("the pre-flight check `{name}` failed"),
                None => "no pre-flight has passed in this server's life".to_owned(),
            })
        } else {
            Some(match self.sign_report.as_ref().and_then(first_open) {
                Some(name) => format!("the sign check `{name}` failed"),
                None => "no sign check has passed in this server's life".to_owned(),
            })
        };
        PreflightReply {
            required: self.go1,
            start_allowed: held.is_none(),
            held,
            report,
            sign_check: self.sign_report.clone(),
            overrides: self.overrides.clone(),
        }
    }

    /// `GET /api/sign-check`'s answer now.
    fn sign_reply(&self) -> SignCheckReply {
        let gate = self.reply();
        let step = self
            .sign_step
            .and_then(|k| SignStep::ALL.get(usize::try_from(k).ok()? - 1).copied());
        let phase = match (&self.sign_step, &self.sign_report) {
            (Some(_), _) => SignCheckPhase::Running,
            (None, _) if self.sign_aborted => SignCheckPhase::Aborted,
            (None, Some(r)) if r.ok => SignCheckPhase::Passed,
            (None, Some(_)) => SignCheckPhase::Failed,
            (None, None) => SignCheckPhase::NotRun,
        };
        SignCheckReply {
            phase,
            step,
            prompt: step.map(SignStep::prompt).unwrap_or_default().to_owned(),
            step_number: self.sign_step.unwrap_or(0),
            steps: 4,
            held_s: 0.0,
            hold_s: 2.0,
            step_elapsed_s: 0.0,
            step_timeout_s: 20.0,
            report: self.sign_report.clone(),
            aborted_because: self
                .sign_aborted
                .then(|| "cancelled by the operator".to_owned()),
            start_allowed: gate.start_allowed,
            held: gate.held,
        }
    }

    /// `POST /api/sign-check`: only in shadow mode, one at a time.
    pub fn start_sign_check(&mut self) -> Result<String, ApiFailure> {
        if !self.shadow || self.sign_step.is_some() {
            return Err(conflict(
                "the sign check runs in a shadow trial, one at a time",
            ));
        }
        self.sign_step = Some(1);
        self.sign_aborted = false;
        Ok(json(&self.sign_reply()))
    }

    /// `GET /api/sign-check`: the next step, or the verdict after the last.
    pub fn sign_check_step(&mut self) -> String {
        if let Some(k) = self.sign_step {
            if k >= 4 {
                self.sign_step = None;
                let report = self
                    .sign_result
                    .clone()
                    .unwrap_or_else(|| PreflightReport::of(Vec::new()));
                self.sign_passed |= report.ok;
                self.sign_report = Some(report);
            } else {
                self.sign_step = Some(k + 1);
            }
        }
        json(&self.sign_reply())
    }

    /// `DELETE /api/sign-check`.
    pub fn cancel_sign_check(&mut self) -> Result<String, ApiFailure> {
        if self.sign_step.take().is_none() {
            return Err(conflict("only a running sign check can be cancelled"));
        }
        self.sign_aborted = true;
        Ok(json(&self.sign_reply()))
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

/// A 409 with `rule`.
fn conflict(rule: &str) -> ApiFailure {
    ApiFailure::from_response(
        409,
        &json(&ErrorBody {
            error: "refused".into(),
            field: None,
            rule: Some(rule.to_owned()),
        }),
    )
}

/// The robot side's scripting, for tests.
impl super::FakeServer {
    /// A sign check has passed in this server's life.
    pub fn pass_sign_check(&self) {
        let mut s = self.lock();
        s.hardware.sign_passed = true;
        s.hardware.sign_report = Some(PreflightReport::of(Vec::new()));
    }

    /// What the next sign check ends with (each of its reads advances one
    /// step; by default every check passes).
    pub fn set_sign_check_result(&self, report: PreflightReport) {
        self.lock().hardware.sign_result = Some(report);
    }
}
