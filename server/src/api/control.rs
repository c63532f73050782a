//! `POST /api/control/start|stop|estop|reset` (DESIGN §8).
//!
//! E-stop bypasses the inbox and is never refused: it takes the next press
//! number and answers once a record shows the loop e-stopped by it. A reset
//! of an e-stop names the press it clears (`{"estop": N}`, N from
//! `GET /api/state`'s `estop.seq`), so no request sent before an e-stop
//! was seen can clear it; a reset never restarts. Every other request is
//! applied by the loop and confirmed, or refused (409 with the rule), or
//! withdrawn unapplied (503).

use std::time::Duration;

use axum::body::Bytes;
use axum::extract::State;
use axum::http::HeaderMap;
use axum::http::header::CONTENT_TYPE;
use axum::{Extension, Json};
use serde::Deserialize;
use tandem_core::control::{
    ControlMode, ControlRequest, EstopPress, EstopSource, Refusal, Role, may_reset, may_start,
    operator_only, reset_admissible, transition,
};
use tandem_core::protocol::control::{
    AutomationReply, ControlReply, EmptyBody, EstopBody, ResetBody,
};
use tandem_core::protocol::trial::TrialLabels;
use tandem_core::telemetry::TelemetryRecord;

use super::error::ApiError;
use super::guard::is_json;
use super::trial;
use super::{ACK_TIMEOUT, AppState};
use crate::backend::BackendKind;
use crate::control::{ControlCommand, Outcome, QueuedCommand, estop_signal};

/// How long a handler whose withdrawal lost the race waits for the
/// loop to finish the tick that took its command.
const TAKEN_GRACE: Duration = Duration::from_millis(100);

/// An optional JSON body: empty means the default.
fn optional_body<T: Default + for<'de> Deserialize<'de>>(body: &Bytes) -> Result<T, ApiError> {
    if body.iter().all(u8::is_ascii_whitespace) {
        return Ok(T::default());
    }
    serde_json::from_slice(body).map_err(|e| ApiError::bad_json(&e))
}

fn conflict(request: &ControlRequest, from: ControlMode, refusal: Refusal) -> ApiError {
    ApiError::Conflict {
        message: format!("cannot {} while {}", request.name(), from.as_str()),
        rule: refusal.rule().to_owned(),
    }
}

/// Waits for the loop's verdict on `cmd`; withdraws it on timeout.
pub(super) async fn confirm(
    state: &AppState,
    cmd: &mut QueuedCommand<'_>,
) -> Result<TelemetryRecord, Outcome> {
    let record = state.board.wait_for_ack(cmd.seq, ACK_TIMEOUT).await;
    let mut outcome = cmd.outcome();
    if record.is_none() || matches!(outcome, Outcome::Pending | Outcome::Taken) {
        outcome = cmd.withdraw();
        if outcome == Outcome::Taken {
            // The loop is inside the tick that applies it: its record is
            // at most a pump flush away.
            let record = state.board.wait_for_ack(cmd.seq, TAKEN_GRACE).await;
            outcome = cmd.outcome();
            cmd.settle();
            return match (outcome, record) {
                (Outcome::Applied, Some(r)) => Ok(r),
                (Outcome::Applied, None) => state.board.latest().ok_or(Outcome::Applied),
                (o, _) => Err(o),
            };
        }
    }
    cmd.settle();
    match (outcome, record) {
        (Outcome::Applied, Some(r)) => Ok(r),
        (Outcome::Applied, None) => state.board.latest().ok_or(Outcome::Applied),
        (o, _) => Err(o),
    }
}

async fn request(
    state: &AppState,
    role: Role,
    request: ControlRequest,
) -> Result<Json<ControlReply>, ApiError> {
    let latest = state.board.latest();
    let from = latest.map(|r| r.control).unwrap_or_default();
    // A reset may not name a press that has not happened; one that names
    // the latest press may clear it only with the authority its presser
    // leaves (a person's: the operator's token). A later press makes the
    // loop refuse the reset, so checking the latest one here is exact.
    if let ControlRequest::Reset { estop } = request {
        let word = state.estop.load(std::sync::atomic::Ordering::SeqCst);
        reset_admissible(estop, word).map_err(|r| conflict(&request, from, r))?;
        let latest = EstopPress::unpack(word).filter(|p| estop == Some(p.seq));
        may_reset(role, latest)?;
    }
    if request == ControlRequest::Start {
        let word = state.estop.load(std::sync::atomic::Ordering::SeqCst);
        let on_robot = state.backend == BackendKind::Go1;
        may_start(role, on_robot, state.automation.is_armed(word))?;
    }
    transition(from, request, latest.and_then(|r| r.estop).map(|p| p.seq))
        .map_err(|e| conflict(&request, from, e.refusal))?;
    if request == ControlRequest::Start {
        recorder_admits(state).await?;
    }
    let mut cmd = state
        .inbox
        .send(|seq| ControlCommand::Request { seq, request })?;
    match confirm(state, &mut cmd).await {
        // An e-stop pressed in the same tick overrode the start: the start
        // did not take, so it is not answered as if it had.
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
        Ok(record) => Ok(Json(ControlReply::from(&record))),
        Err(Outcome::Refused(refusal)) => {
            let latest = state.board.latest();
            let now = latest.map(|r| r.control).unwrap_or(from);
            let mut refused = conflict(&request, now, refusal);
            // The loop judged the wrench it held; the latest record's is
            // the one to name (a tick apart at most).
            if let (Refusal::Preloaded, ApiError::Conflict { message, .. }, Some(r)) =
                (refusal, &mut refused, latest)
            {
                let [fx, fy, tau] = r.u_h;
                message.push_str(&format!(
                    ": the measured force is {:.1} N and the torque {:.2} N·m",
                    fx.hypot(fy),
                    tau
                ));
            }
            Err(refused)
        }
        Err(Outcome::Withdrawn) => Err(ApiError::Unavailable {
            message: "the control loop did not take the request in time; it was withdrawn and changed nothing",
        }),
        Err(_) => Err(ApiError::Unavailable {
            message: "the control loop did not confirm the request in time",
        }),
    }
}

/// A trial is recorded whole or not started: 409 while the recorder cannot
/// write (a test write clears an old failure) or the free space would not
/// hold `[recordings] min_free_minutes` of trial.
async fn recorder_admits(state: &AppState) -> Result<(), ApiError> {
    let (Some(recorder), Some(dir)) = (&state.recorder, &state.recordings_dir) else {
        return Ok(());
    };
    let (health, dir, minutes) = (
        recorder.health().clone(),
        dir.clone(),
        state.min_free_minutes,
    );
    let verdict = tokio::task::spawn_blocking(move || health.admit_start(&dir, minutes))
        .await
        .unwrap_or_else(|e| Err(format!("the recorder's check failed: {e}")));
    verdict.map_err(|rule| ApiError::Conflict {
        message: "cannot start: the trial could not be recorded".to_owned(),
        rule,
    })
}

/// The labels a start carries: none for an empty body or `{}` (the
/// labels in force are kept), else a whole, valid [`TrialLabels`] (400 for
/// an unknown key or a wrong type, 422 for a broken rule).
fn start_labels(body: &Bytes) -> Result<Option<TrialLabels>, ApiError> {
    if body.iter().all(u8::is_ascii_whitespace) {
        return Ok(None);
    }
    let object: serde_json::Map<String, serde_json::Value> =
        serde_json::from_slice(body).map_err(|e| ApiError::bad_json(&e))?;
    if object.is_empty() {
        return Ok(None);
    }
    let labels: TrialLabels = serde_json::from_value(serde_json::Value::Object(object))
        .map_err(|e| ApiError::bad_json(&e))?;
    trial::validate(&labels)?;
    Ok(Some(labels))
}

/// Idle → running. A body with labels (`PUT /api/trial`'s object) is
/// validated before anything is queued, and set before the start is, so
/// the trial this start opens carries them; a start that is then refused
/// or withdrawn puts the labels it replaced back (unless a PUT came in
/// between). An empty body or `{}` keeps the labels in force.
pub async fn start(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    let Some(labels) = start_labels(&body)? else {
        return request(&state, role, ControlRequest::Start).await;
    };
    let previous = state.labels.swap(labels.clone());
    let reply = request(&state, role, ControlRequest::Start).await;
    if reply.is_err() {
        // Every refusal of a start leaves the loop as it was: no trial
        // began, so none took these labels.
        state.labels.restore(&labels, previous);
    }
    reply
}

/// Idle → manual: the operator drives over `/ws/drive` while the deadman
/// lease holds; 409 from running, e-stopped or detached, 403 for the
/// automation token (a deadman is a person's).
pub async fn manual(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    operator_only(role)?;
    optional_body::<EmptyBody>(&body)?;
    request(&state, role, ControlRequest::Manual).await
}

/// Ramp to zero, idle.
pub async fn stop(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    optional_body::<EmptyBody>(&body)?;
    request(&state, role, ControlRequest::Stop).await
}

/// Clear a latch and the controller state; `{"estop": N}` names the
/// e-stop press it clears (required while e-stopped). A press a person
/// made is cleared by the operator's token only (403 naming `token`).
pub async fn reset(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    let body: ResetBody = optional_body(&body)?;
    if body.estop == Some(0) {
        return Err(ApiError::invalid(
            "estop",
            "an e-stop number is 1 or more (GET /api/state's estop.seq)",
        ));
    }
    request(&state, role, ControlRequest::Reset { estop: body.estop }).await
}

/// Zero velocity at the next tick, latched. It bypasses the inbox (a word
/// the loop reads every tick), so a full inbox cannot delay it, and it is
/// never refused: a body it cannot read still e-stops (source `rest`).
/// The automation token's press is a script's (source `script`), whatever
/// its body says, so its reset rule follows who pressed.
pub async fn estop(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    headers: HeaderMap,
    body: Bytes,
) -> Result<Json<ControlReply>, ApiError> {
    let source = if role == Role::Automation {
        EstopSource::Script
    } else if is_json(headers.get(CONTENT_TYPE)) {
        optional_body::<EstopBody>(&body)
            .ok()
            .and_then(|b| b.source)
            .filter(|s| !matches!(s, EstopSource::Signal | EstopSource::Script))
            .unwrap_or_default()
    } else {
        EstopSource::Rest
    };
    press_estop(&state, source).await.map(Json)
}

/// Presses the e-stop for `source` and waits for a record that shows the
/// loop e-stopped by this press (or a later one): what `POST
/// /api/control/estop` and the Foxglove port's e-stop service both do.
///
/// # Errors
/// The loop did not confirm in time (the press stays latched).
pub(crate) async fn press_estop(
    state: &AppState,
    source: EstopSource,
) -> Result<ControlReply, ApiError> {
    let press = estop_signal::press(&state.estop, source);
    confirm_estop(state, press).await
}

/// Waits for a record that shows the loop e-stopped by `press` (or a
/// later one).
///
/// # Errors
/// The loop did not confirm in time (the press stays latched).
pub(crate) async fn confirm_estop(
    state: &AppState,
    press: EstopPress,
) -> Result<ControlReply, ApiError> {
    let wait = async {
        loop {
            if let Some(r) = state.board.latest().filter(|r| {
                r.control == ControlMode::Estopped && r.estop.is_some_and(|p| p.seq >= press.seq)
            }) {
                return Some(r);
            }
            if state.board.loop_ended() {
                return None;
            }
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
    };
    let record = tokio::time::timeout(ACK_TIMEOUT, wait)
        .await
        .ok()
        .flatten()
        .ok_or(ApiError::Unavailable {
            message: "the control loop did not confirm the e-stop in time (it stays pressed)",
        })?;
    Ok(ControlReply {
        control: record.control,
        t: record.t,
        estop: Some(press),
    })
}

/// `POST /api/automation/arm`: from a console (the operator's token; 403
/// for automation's), lets the automation token start the controller on
/// the robot until the next e-stop press.
pub async fn arm_automation(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<AutomationReply>, ApiError> {
    operator_only(role)?;
    optional_body::<EmptyBody>(&body)?;
    state
        .automation
        .arm(state.estop.load(std::sync::atomic::Ordering::SeqCst));
    Ok(Json(automation_reply(&state)))
}

/// `POST /api/automation/disarm`: either token.
pub async fn disarm_automation(
    State(state): State<AppState>,
    body: Bytes,
) -> Result<Json<AutomationReply>, ApiError> {
    optional_body::<EmptyBody>(&body)?;
    state.automation.disarm();
    Ok(Json(automation_reply(&state)))
}

/// Whether automation is armed now (`/api/state`'s `automation` too).
pub(super) fn automation_reply(state: &AppState) -> AutomationReply {
    let word = state.estop.load(std::sync::atomic::Ordering::SeqCst);
    AutomationReply {
        armed: state.automation.is_armed(word),
        required: state.backend == BackendKind::Go1,
    }
}
