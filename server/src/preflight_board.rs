//! The server's pre-flight verdict and the operator's overrides: written
//! by `GET /api/preflight` (a run) and `POST /api/preflight/override`
//! through the operator layer, read by its Start gate and by the recorder
//! (every trial starts with one event per override in force). The control
//! thread never touches it, so a plain mutex is enough.

use std::sync::{Mutex, MutexGuard, PoisonError};

use tandem_core::protocol::preflight::{
    CheckStatus, OverrideBody, PreflightReply, PreflightReport,
};

/// Why a live Start is held.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Held {
    /// The check that holds it (`preflight` when none has run).
    pub check: String,
    /// The rule, in words.
    pub rule: String,
}

#[derive(Debug, Default)]
struct State {
    last: Option<PreflightReport>,
    passed: bool,
    overrides: Vec<OverrideBody>,
}

/// The verdict, shared as `Arc<PreflightBoard>`.
#[derive(Debug, Default)]
pub struct PreflightBoard {
    state: Mutex<State>,
}

impl PreflightBoard {
    fn lock(&self) -> MutexGuard<'_, State> {
        // Every write is one assignment or push: a panic leaves no half.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Files a run: once one passed, Start stays allowed for the server's
    /// life (a later failed run is reported, and holds nothing).
    pub fn record(&self, report: PreflightReport) {
        let mut s = self.lock();
        s.passed |= report.ok;
        s.last = Some(report);
    }

    /// Records the operator's override of `body.check`.
    ///
    /// # Errors
    /// The rule broken: no run yet, a check the last run did not fail, or
    /// an empty or overlong name or reason.
    pub fn override_check(&self, body: OverrideBody) -> Result<(), Held> {
        let reason = body.reason.trim();
        if reason.is_empty() || reason.chars().count() > 200 {
            return Err(held(
                "reason",
                "must be 1 to 200 characters of why it is safe",
            ));
        }
        if reason.chars().any(char::is_control) {
            return Err(held("reason", "must be printable: no control characters"));
        }
        let mut s = self.lock();
        let Some(last) = &s.last else {
            return Err(held(
                "check",
                "no pre-flight has run yet: GET /api/preflight first",
            ));
        };
        match last.check(&body.check) {
            Some(c) if c.status != CheckStatus::Pass => {}
            Some(_) => {
                return Err(held(
                    "check",
                    "passed in the last pre-flight: nothing to override",
                ));
            }
            None => return Err(held("check", "is not a check of the pre-flight")),
        }
        if !s.overrides.iter().any(|o| o.check == body.check) {
            s.overrides.push(OverrideBody {
                check: body.check,
                reason: reason.to_owned(),
            });
        }
        Ok(())
    }

    /// Whether a live Start may go now. Shadow mode never moves the robot,
    /// so the pre-flight never holds it.
    ///
    /// # Errors
    /// [`Held`] naming the first check that did not pass and is not
    /// overridden.
    pub fn gate(&self, shadow: bool) -> Result<(), Held> {
        if shadow {
            return Ok(());
        }
        let s = self.lock();
        if s.passed {
            return Ok(());
        }
        let Some(last) = &s.last else {
            return Err(held(
                "preflight",
                "no pre-flight has passed in this server's life: run GET /api/preflight (or tandem doctor before serve)",
            ));
        };
        let open = last
            .checks
            .iter()
            .find(|c| !c.ok && !s.overrides.iter().any(|o| o.check == c.name));
        match open {
            None => Ok(()),
            Some(c) => Err(Held {
                check: c.name.clone(),
                rule: format!(
                    "the pre-flight check `{}` failed ({}): fix it and run the pre-flight again, or override it with a reason (POST /api/preflight/override)",
                    c.name, c.value
                ),
            }),
        }
    }

    /// The overrides in force, in order.
    #[must_use]
    pub fn overrides(&self) -> Vec<OverrideBody> {
        self.lock().overrides.clone()
    }

    /// `GET /api/preflight`'s reply; `required` is the backend's.
    #[must_use]
    pub fn reply(&self, required: bool) -> PreflightReply {
        let report = self.lock().last.clone();
        let overrides = self.overrides();
        PreflightReply {
            required,
            start_allowed: !required || self.gate(false).is_ok(),
            report,
            overrides,
        }
    }
}

fn held(check: &str, rule: &str) -> Held {
    Held {
        check: check.to_owned(),
        rule: rule.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::preflight::{Measurements, judge};

    fn failing() -> PreflightReport {
        judge(&Measurements::default())
    }

    #[test]
    fn start_is_held_until_a_run_passes_or_every_failure_is_overridden() {
        let board = PreflightBoard::default();
        let err = board.gate(false).expect_err("no run yet");
        assert_eq!(err.check, "preflight");
        assert!(board.gate(true).is_ok(), "shadow is never held");
        board.record(failing());
        assert_eq!(board.gate(false).expect_err("failed").check, "robot_link");
        let why = |check: &str| OverrideBody {
            check: check.into(),
            reason: "bench test, robot on its stand".into(),
        };
        board
            .override_check(why("robot_link"))
            .expect("a failed check");
        // The next failed check holds it now.
        assert_eq!(board.gate(false).expect_err("next").check, "robot_crc");
        let failed: Vec<String> = failing()
            .checks
            .into_iter()
            .filter(|c| !c.ok)
            .map(|c| c.name)
            .collect();
        for name in &failed {
            board.override_check(why(name)).expect("failed check");
        }
        assert!(board.gate(false).is_ok());
        assert_eq!(board.overrides().len(), failed.len(), "each once");
        assert!(board.reply(true).start_allowed);
    }

    #[test]
    fn overrides_name_a_failed_check_and_a_reason() {
        let board = PreflightBoard::default();
        let body = |check: &str, reason: &str| OverrideBody {
            check: check.into(),
            reason: reason.into(),
        };
        assert_eq!(
            board
                .override_check(body("loop", "ok"))
                .expect_err("no run")
                .field(),
            "check"
        );
        board.record(failing());
        assert_eq!(
            board
                .override_check(body("loop", " "))
                .expect_err("empty")
                .field(),
            "reason"
        );
        assert_eq!(
            board
                .override_check(body("nope", "x"))
                .expect_err("unknown")
                .field(),
            "check"
        );
        assert!(board.override_check(body("loop", "x\u{7}")).is_err());
    }

    #[test]
    fn a_passed_run_allows_start_for_the_servers_life() {
        let board = PreflightBoard::default();
        let mut report = failing();
        report.checks.iter_mut().for_each(|c| c.ok = true);
        board.record(PreflightReport::of(report.checks));
        assert!(board.gate(false).is_ok());
        board.record(failing());
        assert!(board.gate(false).is_ok(), "a later failure holds nothing");
        assert!(!board.reply(true).report.expect("last").ok);
    }

    impl Held {
        fn field(&self) -> &str {
            &self.check
        }
    }
}
