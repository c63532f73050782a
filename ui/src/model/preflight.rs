//! The pre-flight panel's state (go1 backend): the last run's report as
//! the server answered it (`GET /api/preflight`, which measures for about
//! 3 s), the reason typed beside each check that did not pass, and
//! whether the server holds Start on it. The dashboard runs no check of
//! its own: the rows are the server's, the override rules the server's
//! too (checked here first only so a refusal can be said at the box).

use std::collections::BTreeMap;

use tandem_core::protocol::preflight::{CheckStatus, OverrideBody, PreflightCheck, PreflightReply};

/// The override that waives the whole sign check (the server's name).
pub const WHOLE_SIGN_CHECK: &str = "sign_check";

/// The server's longest override reason (`OverrideBody::reason`).
pub const MAX_REASON_CHARS: usize = 200;

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The server's check.
    pub check: PreflightCheck,
    /// An override is in force for it (with this reason).
    pub overridden: Option<String>,
    /// It did not pass and is not overridden: the operator may override
    /// it with a reason.
    pub may_override: bool,
}

/// The panel's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Preflight {
    /// The server's last answer.
    pub reply: Option<PreflightReply>,
    /// A run is on its way (the button is off meanwhile).
    pub running: bool,
    /// Why the last run or override failed.
    pub error: Option<String>,
    /// The reason typed beside each check, by name.
    pub reasons: BTreeMap<String, String>,
    /// The Start gate as a sign check's answer gave it, when that came
    /// after the pre-flight's (`start_allowed`, `held`).
    pub newer_gate: Option<(bool, Option<String>)>,
}

impl Preflight {
    /// The Run button: whether to send the run (not while one is on its
    /// way).
    pub fn run(&mut self) -> bool {
        if self.running {
            return false;
        }
        self.running = true;
        self.error = None;
        true
    }

    /// The server's answer (to a run or an override).
    pub fn answered(&mut self, reply: PreflightReply) {
        self.running = false;
        self.error = None;
        // A reason whose override is now in force has done its work.
        for o in &reply.overrides {
            self.reasons.remove(&o.check);
        }
        self.reply = Some(reply);
        self.newer_gate = None;
    }

    /// The Start gate a sign check's answer carries (newer than the last
    /// pre-flight's).
    pub fn gate_changed(&mut self, start_allowed: bool, held: Option<String>) {
        self.newer_gate = Some((start_allowed, held));
    }

    /// A run or override failed: why, shown in the panel.
    pub fn failed(&mut self, why: String) {
        self.running = false;
        self.error = Some(why);
    }

    /// The rows of the last report, with their overrides.
    #[must_use]
    pub fn rows(&self) -> Vec<Row> {
        let Some(reply) = &self.reply else {
            return Vec::new();
        };
        let checks = reply.report.as_ref().map_or(&[][..], |r| &r.checks);
        let signs = reply.sign_check.as_ref().map_or(&[][..], |r| &r.checks);
        let sign_passed = reply.sign_check.as_ref().is_some_and(|r| r.ok);
        // The whole sign check, waivable on a bench with nobody at the
        // object, while none has passed (the server's `sign_check`).
        let whole = (reply.required && !sign_passed).then(|| PreflightCheck {
            name: WHOLE_SIGN_CHECK.to_owned(),
            value: "no sign check has passed in this server's life".to_owned(),
            limit: "a sign check passed, or waived with a reason".to_owned(),
            ok: false,
            status: CheckStatus::Skipped,
            hint: "run the sign check in a shadow trial (below), or waive it where nobody is at the object to push it".to_owned(),
        });
        checks
            .iter()
            .chain(signs)
            .chain(whole.as_ref())
            .map(|c| {
                let overridden = reply
                    .overrides
                    .iter()
                    .find(|o| o.check == c.name)
                    .map(|o| o.reason.clone());
                Row {
                    may_override: c.status != CheckStatus::Pass && overridden.is_none(),
                    overridden,
                    check: c.clone(),
                }
            })
            .collect()
    }

    /// The Override button of `check`: the body with the typed reason, or
    /// why the server would refuse it.
    ///
    /// # Errors
    /// An empty or too long reason, or one with a control character.
    pub fn override_body(&mut self, check: &str) -> Result<OverrideBody, String> {
        let reason = self.reasons.get(check).map_or("", |r| r.trim()).to_owned();
        let why = if reason.is_empty() {
            Some("say why it is safe to go on without it".to_owned())
        } else if reason.chars().count() > MAX_REASON_CHARS {
            Some(format!("at most {MAX_REASON_CHARS} characters"))
        } else if reason.chars().any(char::is_control) {
            Some("one line, no control characters".to_owned())
        } else {
            None
        };
        if let Some(why) = why {
            self.error = Some(format!("override of `{check}`: {why}"));
            return Err(why);
        }
        self.error = None;
        Ok(OverrideBody {
            check: check.to_owned(),
            reason,
        })
    }

    /// Why the server holds Start (`None`: it does not, or nothing is
    /// known yet). The gate is the server's: a Start it refuses says so
    /// anyway; this only keeps the button off, and says why, once the
    /// last answer shows the hold. In shadow nothing is held.
    #[must_use]
    pub fn start_hold(&self, shadow: bool) -> Option<String> {
        let reply = self.reply.as_ref()?;
        let (allowed, held) = self
            .newer_gate
            .clone()
            .unwrap_or((reply.start_allowed, reply.held.clone()));
        if shadow || !reply.required || allowed {
            return None;
        }
        if let Some(why) = held {
            return Some(format!("Start is held: {why}"));
        }
        let open: Vec<String> = self
            .rows()
            .into_iter()
            .filter(|r| r.may_override)
            .map(|r| format!("`{}`", r.check.name))
            .collect();
        Some(if open.is_empty() {
            "Start is held until a pre-flight passes: run it".to_owned()
        } else {
            format!(
                "Start is held by the pre-flight: {} did not pass; fix and run again, or override with a reason",
                open.join(", ")
            )
        })
    }
}

#[cfg(test)]
#[path = "preflight_tests.rs"]
mod tests;
