//! Start, stop, reset and manual: the requests of the transition table
//! (`tandem_core::control::transition`), checked against the caller's
//! authority and the state the loop last showed, queued, and answered by
//! the loop's verdict. A reset of an e-stop names the press it clears (its
//! number, from `GET /api/state`'s `estop.seq`), so no request sent before
//! an e-stop was seen can clear it; a reset never restarts.

use std::time::Duration;

use tandem_core::control::{
    ControlMode, ControlRequest, EstopPress, Refusal, Role, may_reset, may_start, operator_only,
    reset_admissible, transition,
};
use tandem_core::protocol::control::ControlReply;
use tandem_core::protocol::trial::TrialLabels;
use tandem_core::telemetry::TelemetryRecord;

use super::{ACK_TIMEOUT, Operator, OperatorError};
use crate::control::{ControlCommand, Outcome, QueuedCommand};

/// How long a request whose withdrawal lost the race waits for the loop
/// to finish the tick that took it.
const TAKEN_GRACE: Duration = Duration::from_millis(100);

fn conflict(request: &ControlRequest, from: ControlMode, refusal: Refusal) -> OperatorError {
    OperatorError::conflict(
        format!("cannot {} while {}", request.name(), from.as_str()),
        refusal.rule(),
    )
}

impl Operator {
    /// Waits for the loop's verdict on `cmd`; withdraws it on timeout.
    pub(super) async fn confirm(
        &self,
        cmd: &mut QueuedCommand<'_>,
    ) -> Result<TelemetryRecord, Outcome> {
        let board = self.board();
        let record = board.wait_for_ack(cmd.seq, ACK_TIMEOUT).await;
        let mut outcome = cmd.outcome();
        let record = if record.is_none() || matches!(outcome, Outcome::Pending | Outcome::Taken) {
            outcome = cmd.withdraw();
            if outcome == Outcome::Taken {
                // The loop is inside the tick that applies it: its record
                // is at most a pump flush away.
                let record = board.wait_for_ack(cmd.seq, TAKEN_GRACE).await;
                outcome = cmd.outcome();
                record
            } else {
                record
            }
        } else {
            record
        };
        cmd.settle();
        match (outcome, record) {
            (Outcome::Applied, Some(r)) => Ok(r),
            (Outcome::Applied, None) => board.latest().ok_or(Outcome::Applied),
            (o, _) => Err(o),
        }
    }

    async fn request(
        &self,
        role: Role,
        request: ControlRequest,
    ) -> Result<ControlReply, OperatorError> {
        let latest = self.board().latest();
        let from = latest.map(|r| r.control).unwrap_or_default();
        // A reset may not name a press that has not happened; one that
        // names the latest press may clear it only with the authority its
        // presser leaves (a person's: the operator's token). A later press
        // makes the loop refuse the reset, so checking the latest one here
        // is exact.
        if let ControlRequest::Reset { estop } = request {
            let word = self.estop_word();
            reset_admissible(estop, word).map_err(|r| conflict(&request, from, r))?;
            let latest = EstopPress::unpack(word).filter(|p| estop == Some(p.seq));
            may_reset(role, latest)?;
        }
        if request == ControlRequest::Start {
            let on_robot = self.backend().is_robot();
            may_start(role, on_robot, self.automation.is_armed(self.estop_word()))?;
        }
        transition(from, request, latest.and_then(|r| r.estop).map(|p| p.seq))
            .map_err(|e| conflict(&request, from, e.refusal))?;
        if request == ControlRequest::Start {
            // Who asks and what the table allows come first; then whether
            // the robot is ready: on the robot a live start is held until
            // the pre-flight passed or was overridden. A start in shadow
            // moves nothing and is never held (`start` holds the shadow
            // lock, so the mode read here is the one the start runs in).
            self.preflight_gate(self.in_shadow())?;
            self.recorder_admits().await?;
        }
        let mut cmd = self
            .parts
            .inbox
            .send(|seq| ControlCommand::Request { seq, request })?;
        match self.confirm(&mut cmd).await {
            // An e-stop pressed in the same tick overrode the start: the
            // start did not take, so it is not answered as if it had.
            Ok(record)
                if matches!(request, ControlRequest::Start | ControlRequest::Manual)
                    && record.control == ControlMode::Estopped =>
            {
                Err(conflict(
                    &request,
                    ControlMode::Estopped,
                    Refusal::EstopLatched,
                ))
            }
            Ok(record) => Ok(ControlReply::from(&record)),
            Err(Outcome::Refused(refusal)) => Err(self.refused(&request, from, refusal)),
            Err(Outcome::Withdrawn) => Err(OperatorError::Unavailable {
                message: "the control loop did not take the request in time; it was withdrawn and changed nothing",
            }),
            Err(_) => Err(OperatorError::Unavailable {
                message: "the control loop did not confirm the request in time",
            }),
        }
    }

    /// The loop's refusal, in the state it is in now.
    fn refused(
        &self,
        request: &ControlRequest,
        from: ControlMode,
        refusal: Refusal,
    ) -> OperatorError {
        let latest = self.board().latest();
        let now = latest.map(|r| r.control).unwrap_or(from);
        let mut refused = conflict(request, now, refusal);
        // The loop judged the wrench it held; the latest record's is the
        // one to name (a tick apart at most).
        if let (Refusal::Preloaded, OperatorError::Conflict { message, .. }, Some(r)) =
            (refusal, &mut refused, latest)
        {
            let [fx, fy, tau] = r.u_h;
            message.push_str(&format!(
                ": the measured force is {:.1} N and the torque {:.2} N·m",
                fx.hypot(fy),
                tau
            ));
        }
        refused
    }

    /// A trial is recorded whole or not started: refused while the
    /// recorder cannot write (a test write clears an old failure) or the
    /// free space would not hold `[recordings] min_free_minutes` of trial.
    async fn recorder_admits(&self) -> Result<(), OperatorError> {
        let (Some(recorder), Some(dir)) = (&self.parts.recorder, &self.parts.recordings_dir) else {
            return Ok(());
        };
        let (health, dir, minutes) = (
            recorder.health().clone(),
            dir.clone(),
            self.parts.min_free_minutes,
        );
        let verdict = tokio::task::spawn_blocking(move || health.admit_start(&dir, minutes))
            .await
            .unwrap_or_else(|e| Err(format!("the recorder's check failed: {e}")));
        verdict.map_err(|rule| {
            OperatorError::conflict("cannot start: the trial could not be recorded", rule)
        })
    }

    /// Idle → running. Labels, when given, are checked before anything is
    /// queued and set before the start is, so the trial this start opens
    /// carries them; a start that is then refused or withdrawn puts the
    /// labels it replaced back (unless they were set again in between).
    /// Without labels the ones in force are kept.
    ///
    /// # Errors
    /// A label breaking its rule, the caller's authority, the transition
    /// table, the recorder, or the loop not confirming in time.
    pub async fn start(
        &self,
        role: Role,
        labels: Option<TrialLabels>,
    ) -> Result<ControlReply, OperatorError> {
        // No shadow change lands between here and the loop's verdict, so
        // `self.in_shadow()` is the mode this start runs in: a gate on
        // starts holds only a live one (a start in shadow moves nothing).
        let _shadow = self.shadow_lock.lock().await;
        let Some(labels) = labels else {
            return self.request(role, ControlRequest::Start).await;
        };
        labels.validate()?;
        let previous = self.parts.labels.swap(labels.clone());
        let reply = self.request(role, ControlRequest::Start).await;
        if reply.is_err() {
            // Every refusal of a start leaves the loop as it was: no trial
            // began, so none took these labels.
            self.parts.labels.restore(&labels, previous);
        }
        reply
    }

    /// Ramp to zero, idle.
    ///
    /// # Errors
    /// The transition table, or the loop not confirming in time.
    pub async fn stop(&self, role: Role) -> Result<ControlReply, OperatorError> {
        self.request(role, ControlRequest::Stop).await
    }

    /// Idle → manual: the operator drives while the deadman lease holds;
    /// refused from running, e-stopped or detached, and for a script (a
    /// deadman is a person's).
    ///
    /// # Errors
    /// The caller's authority, the transition table, or the loop.
    pub async fn manual(&self, role: Role) -> Result<ControlReply, OperatorError> {
        operator_only(role)?;
        if let Err(refusal) = tandem_core::control::manual_admitted(self.in_shadow()) {
            let from = self.board().latest().map(|r| r.control).unwrap_or_default();
            return Err(conflict(&ControlRequest::Manual, from, refusal));
        }
        self.request(role, ControlRequest::Manual).await
    }

    /// Clears a latch and the controller state; `estop` names the e-stop
    /// press it clears (required while e-stopped). A press a person made
    /// is cleared by the operator's token only.
    ///
    /// # Errors
    /// Press 0, a press that is not the latest, the caller's authority,
    /// the transition table, or the loop.
    pub async fn reset(
        &self,
        role: Role,
        estop: Option<u64>,
    ) -> Result<ControlReply, OperatorError> {
        if estop == Some(0) {
            return Err(OperatorError::invalid(
                "estop",
                "an e-stop number is 1 or more (GET /api/state's estop.seq)",
            ));
        }
        self.request(role, ControlRequest::Reset { estop }).await
    }

    /// Queues a ramped stop that nobody waits for: the recorder's answer
    /// to a failure it cannot recover from, applied and recorded like any
    /// other stop.
    pub fn stop_unwatched(&self) {
        let sent = self.parts.inbox.send(|seq| ControlCommand::Request {
            seq,
            request: ControlRequest::Stop,
        });
        if let Ok(mut queued) = sent {
            // Nobody waits on it: it is not withdrawn on drop.
            queued.settle();
        }
    }
}
