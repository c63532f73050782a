//! The sign check's state in the dashboard: the server's last answer to
//! `GET|POST|DELETE /api/sign-check`, a request on its way, the error to
//! show, and when to read the progress again. The steps and the judging
//! are the server's; the dashboard shows the prompt big, how long the
//! force has held, and the verdict's rows in the pre-flight's form.

use tandem_core::protocol::sign_check::{SignCheckPhase, SignCheckReply};

/// How often a running check's progress is read, s.
pub const POLL_S: f64 = 0.25;

/// The panel's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SignCheckView {
    /// The server's last answer.
    pub reply: Option<SignCheckReply>,
    /// A start or cancel is on its way (its button is off meanwhile).
    pub asked: bool,
    /// Why the last request failed.
    pub error: Option<String>,
    next_poll_s: f64,
}

impl SignCheckView {
    /// The Start button: whether to send it (not while a request is on
    /// its way or a check runs).
    pub fn start(&mut self) -> bool {
        if self.asked || self.running() {
            return false;
        }
        self.asked = true;
        self.error = None;
        true
    }

    /// The Cancel button: whether to send it (only while one runs).
    pub fn cancel(&mut self) -> bool {
        if self.asked || !self.running() {
            return false;
        }
        self.asked = true;
        true
    }

    /// The server's answer.
    pub fn answered(&mut self, reply: SignCheckReply) {
        self.asked = false;
        self.error = None;
        self.reply = Some(reply);
    }

    /// A request failed: why, shown in the panel.
    pub fn failed(&mut self, why: String) {
        self.asked = false;
        self.error = Some(why);
    }

    /// A check is running on the server, as last answered.
    #[must_use]
    pub fn running(&self) -> bool {
        self.reply
            .as_ref()
            .is_some_and(|r| r.phase == SignCheckPhase::Running)
    }

    /// Whether to read the progress now (every [`POLL_S`] while a check
    /// runs or a start is on its way).
    pub fn poll_due(&mut self, now_s: f64) -> bool {
        if !(self.running() || self.asked) || now_s < self.next_poll_s {
            return false;
        }
        self.next_poll_s = now_s + POLL_S;
        true
    }

    /// One line on where it stands.
    #[must_use]
    pub fn status(&self) -> String {
        let Some(r) = &self.reply else {
            return "not run in this dashboard".to_owned();
        };
        match r.phase {
            SignCheckPhase::NotRun => "not run yet in this server's life".to_owned(),
            SignCheckPhase::Running => format!(
                "step {}/{}: held {:.1} of {:.1} s",
                r.step_number, r.steps, r.held_s, r.hold_s
            ),
            SignCheckPhase::Passed => "passed: every sign and chamber as DESIGN says".to_owned(),
            SignCheckPhase::Failed => {
                let first = r
                    .report
                    .as_ref()
                    .and_then(|rep| rep.first_failed.as_deref())
                    .unwrap_or("?");
                format!("failed: first not passed {first}")
            }
            SignCheckPhase::Aborted => format!(
                "aborted: {}",
                r.aborted_because.as_deref().unwrap_or("no reason given")
            ),
        }
    }

    /// The prompt to show big while a check runs.
    #[must_use]
    pub fn prompt(&self) -> Option<&str> {
        self.reply
            .as_ref()
            .filter(|r| r.phase == SignCheckPhase::Running)
            .map(|r| r.prompt.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::protocol::sign_check::SignStep;

    fn running(step: SignStep, held_s: f64) -> SignCheckReply {
        SignCheckReply {
            phase: SignCheckPhase::Running,
            step: Some(step),
            prompt: step.prompt().to_owned(),
            step_number: 2,
            steps: 4,
            held_s,
            hold_s: 2.0,
            step_elapsed_s: 1.0,
            step_timeout_s: 20.0,
            report: None,
            aborted_because: None,
            start_allowed: false,
            held: Some("held".into()),
        }
    }

    #[test]
    fn a_running_check_is_polled_and_its_prompt_shown() {
        let mut v = SignCheckView::default();
        assert!(!v.poll_due(0.0), "nothing to poll before a start");
        assert!(v.start());
        assert!(!v.start(), "one request at a time");
        assert!(v.poll_due(0.0), "a start on its way is followed");
        v.answered(running(SignStep::PushForward, 0.5));
        assert_eq!(v.prompt(), Some(SignStep::PushForward.prompt()));
        assert_eq!(v.status(), "step 2/4: held 0.5 of 2.0 s");
        assert!(!v.poll_due(0.1), "not before the poll period");
        assert!(v.poll_due(0.3));
        assert!(v.cancel());
    }

    #[test]
    fn a_finished_check_says_its_verdict_and_is_not_polled() {
        let mut v = SignCheckView::default();
        let mut r = running(SignStep::TwistClockwise, 2.0);
        r.phase = SignCheckPhase::Aborted;
        r.aborted_because = Some("the loop left shadow mode".into());
        v.answered(r);
        assert!(!v.poll_due(10.0));
        assert_eq!(v.prompt(), None);
        assert_eq!(v.status(), "aborted: the loop left shadow mode");
        assert!(!v.cancel(), "nothing to cancel");
        v.failed("the sign check refused: 409".into());
        assert!(v.error.is_some());
    }
}
