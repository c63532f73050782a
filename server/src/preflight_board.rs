//! The server's pre-flight and sign check verdicts and the operator's
//! overrides: written by `GET /api/preflight` (a run), the sign check's
//! end and `POST /api/preflight/override` through the operator layer, read
//! by its Start gate and by the recorder (every trial starts with one
//! event per override in force). The control thread never touches it, so
//! a plain mutex is enough.

use std::sync::{Mutex, MutexGuard, PoisonError};

use tandem_core::preflight::sign_check::SIGN_CHECK_NAMES;
use tandem_core::protocol::preflight::{
    CheckStatus, OverrideBody, PreflightReply, PreflightReport,
};

/// The override that waives the whole sign check: a bench without a
/// person at the object cannot push it.
pub const WHOLE_SIGN_CHECK: &str = "sign_check";

/// Why a live Start is held.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Held {
    /// The check that holds it (`preflight` or `sign_check` when none has
    /// run).
    pub check: String,
    /// The rule, in words.
    pub rule: String,
}

/// One stage's runs: the last, and whether one passed.
#[derive(Debug, Default)]
struct Stage {
    last: Option<PreflightReport>,
    passed: bool,
}

impl Stage {
    fn record(&mut self, report: PreflightReport) {
        self.passed |= report.ok;
        self.last = Some(report);
    }

    /// The first failed check of the last run not overridden.
    fn open<'a>(
        &'a self,
        overrides: &[OverrideBody],
    ) -> Option<&'a tandem_core::protocol::preflight::PreflightCheck> {
        self.last.as_ref().and_then(|last| {
            last.checks
                .iter()
                .find(|c| !c.ok && !overrides.iter().any(|o| o.check == c.name))
        })
    }
}

#[derive(Debug, Default)]
struct State {
    preflight: Stage,
    sign: Stage,
    overrides: Vec<OverrideBody>,
}

/// The verdicts, shared as `Arc<PreflightBoard>`.
#[derive(Debug, Default)]
pub struct PreflightBoard {
    state: Mutex<State>,
}

impl PreflightBoard {
    fn lock(&self) -> MutexGuard<'_, State> {
        // Every write is one assignment or push: a panic leaves no half.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Files a pre-flight run: once one passed, it holds Start no more for
    /// the server's life (a later failed run is reported, and holds
    /// nothing).
    pub fn record(&self, report: PreflightReport) {
        self.lock().preflight.record(report);
    }

    /// Files a finished sign check, by the same rule.
    pub fn record_sign_check(&self, report: PreflightReport) {
        self.lock().sign.record(report);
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
        if body.check == WHOLE_SIGN_CHECK {
            if s.sign.passed {
                return Err(held(
                    "check",
                    "the sign check passed in this server's life: nothing to override",
                ));
            }
        } else {
            let (stage, none_yet) = if SIGN_CHECK_NAMES.contains(&body.check.as_str()) {
                (
                    &s.sign,
                    "no sign check has finished yet: run one (POST /api/sign-check), or override `sign_check` as a whole",
                )
            } else {
                (
                    &s.preflight,
                    "no pre-flight has run yet: GET /api/preflight first",
                )
            };
            let Some(last) = &stage.last else {
                return Err(held("check", none_yet));
            };
            match last.check(&body.check) {
                Some(c) if c.status != CheckStatus::Pass => {}
                Some(_) => {
                    return Err(held("check", "passed in the last run: nothing to override"));
                }
                None => {
                    return Err(held(
                        "check",
                        "is not a check of the pre-flight or the sign check",
                    ));
                }
            }
        }
        if !s.overrides.iter().any(|o| o.check == body.check) {
            s.overrides.push(OverrideBody {
                check: body.check,
                reason: reason.to_owned(),
            });
        }
        Ok(())
    }

    /// Whether a live Start may go now: the pre-flight first, then the
    /// sign check. Shadow mode never moves the robot, so neither holds it.
    ///
    /// # Errors
    /// [`Held`] naming the first check that did not pass and is not
    /// overridden.
    pub fn gate(&self, shadow: bool) -> Result<(), Held> {
        if shadow {
            return Ok(());
        }
        let s = self.lock();
        Self::preflight_gate(&s)?;
        Self::sign_gate(&s)
    }

    fn preflight_gate(s: &State) -> Result<(), Held> {
        if s.preflight.passed {
            return Ok(());
        }
        if s.preflight.last.is_none() {
            return Err(held(
                "preflight",
                "no pre-flight has passed in this server's life: run GET /api/preflight (or tandem doctor before serve)",
            ));
        }
        match s.preflight.open(&s.overrides) {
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

    fn sign_gate(s: &State) -> Result<(), Held> {
        if s.sign.passed || s.overrides.iter().any(|o| o.check == WHOLE_SIGN_CHECK) {
            return Ok(());
        }
        if s.sign.last.is_none() {
            return Err(held(
                WHOLE_SIGN_CHECK,
                "no sign check has passed in this server's life: run one in a shadow trial (POST /api/sign-check, tandem sign-check), or override `sign_check` with a reason",
            ));
        }
        match s.sign.open(&s.overrides) {
            None => Ok(()),
            Some(c) => Err(Held {
                check: c.name.clone(),
                rule: format!(
                    "the sign check `{}` failed ({}): {}; fix it and run the sign check again, or override it with a reason (POST /api/preflight/override)",
                    c.name, c.value, c.hint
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
        let gate = if required { self.gate(false) } else { Ok(()) };
        let s = self.lock();
        PreflightReply {
            required,
            start_allowed: gate.is_ok(),
            held: gate.err().map(|h| h.rule),
            report: s.preflight.last.clone(),
            sign_check: s.sign.last.clone(),
            overrides: s.overrides.clone(),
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
        // The pre-flight holds no more; the sign check, never run, does.
        let held = board.gate(false).expect_err("no sign check");
        assert_eq!(held.check, WHOLE_SIGN_CHECK);
        assert_eq!(board.reply(true).held, Some(held.rule));
        board
            .override_check(why(WHOLE_SIGN_CHECK))
            .expect("a sign check not passed can be waived");
        assert!(board.gate(false).is_ok());
        assert_eq!(board.overrides().len(), failed.len() + 1, "each once");
        let reply = board.reply(true);
        assert!(reply.start_allowed && reply.held.is_none());
    }

    fn passing() -> PreflightReport {
        let mut report = failing();
        report.checks.iter_mut().for_each(|c| c.ok = true);
        PreflightReport::of(report.checks)
    }

    fn sign_check(failed: Option<&str>) -> PreflightReport {
        PreflightReport::of(
            SIGN_CHECK_NAMES
                .iter()
                .map(|name| {
                    let mut c = failing().checks[0].clone();
                    c.name = (*name).to_owned();
                    c.ok = Some(*name) != failed;
                    c.status = if c.ok {
                        CheckStatus::Pass
                    } else {
                        CheckStatus::Fail
                    };
                    c
                })
                .collect(),
        )
    }

    #[test]
    fn a_failed_sign_check_holds_start_until_it_passes_or_is_overridden() {
        let board = PreflightBoard::default();
        board.record(passing());
        board.record_sign_check(sign_check(Some("sign_chambers")));
        let held = board.gate(false).expect_err("failed sign check");
        assert_eq!(held.check, "sign_chambers");
        assert!(
            held.rule.contains("run the sign check again"),
            "{}",
            held.rule
        );
        assert!(board.gate(true).is_ok(), "shadow is never held");
        let why = OverrideBody {
            check: "sign_push_forward".into(),
            reason: "x".into(),
        };
        assert!(board.override_check(why).is_err(), "it passed");
        board.record_sign_check(sign_check(None));
        assert!(board.gate(false).is_ok());
        board.record_sign_check(sign_check(Some("sign_rest")));
        assert!(board.gate(false).is_ok(), "a later failure holds nothing");
        let whole = OverrideBody {
            check: WHOLE_SIGN_CHECK.into(),
            reason: "x".into(),
        };
        assert!(
            board.override_check(whole).is_err(),
            "passed: nothing to waive"
        );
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
        board.record_sign_check(sign_check(None));
        board.record(passing());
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
