//! The control state machine: five states, five requests, one table
//! (DESIGN §8; `manual`, the operator's drive with a deadman). An e-stop wins from every state; a latch is left only by a
//! reset, and an e-stop latch only by a reset that names the latest press
//! ([`super::estop`]); a reset never restarts: running again is a separate
//! start (ISO 13850).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::estop::EstopPress;

/// The controller's state as the API and telemetry report it.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum ControlMode {
    /// Not following the person; the command ramps to (or is) zero.
    #[default]
    Idle,
    /// The admittance law drives the robot.
    Running,
    /// Zero velocity, latched until a reset that names the e-stop.
    Estopped,
    /// The object left the cup: zero velocity, latched until a reset.
    Detached,
    /// The operator drives the robot (positioning between trials) while a
    /// deadman lease holds; the admittance law does not run. Entered from
    /// idle only; left by stop (ramp), e-stop (latched) or a lost lease
    /// (ramp to idle).
    Manual,
}

impl ControlMode {
    /// Every state.
    pub const ALL: [Self; 5] = [
        Self::Idle,
        Self::Running,
        Self::Estopped,
        Self::Detached,
        Self::Manual,
    ];

    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Running => "running",
            Self::Estopped => "estopped",
            Self::Detached => "detached",
            Self::Manual => "manual",
        }
    }

    /// Whether the state latches zero velocity until a reset.
    #[must_use]
    pub fn is_latched(self) -> bool {
        matches!(self, Self::Estopped | Self::Detached)
    }
}

/// What an operator (the API) can ask of the control loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ControlRequest {
    /// Follow the person (from idle).
    Start,
    /// Ramp the command to zero and go idle.
    Stop,
    /// Zero velocity at the next tick, latched; the press's number and
    /// source are kept for the reset that may clear it.
    Estop(EstopPress),
    /// Clear a latch and the controller state (v, E, pose); from idle,
    /// e-stopped or detached. From e-stopped it must name the latest
    /// press (`Some(seq)`); elsewhere the number is not needed.
    Reset {
        /// The e-stop this reset clears, as the client last saw it.
        estop: Option<u64>,
    },
    /// Hand the robot to the operator's drive (from idle only).
    Manual,
}

impl ControlRequest {
    /// The request's name on the wire (`start`, `stop`, `estop`, `reset`).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Start => "start",
            Self::Stop => "stop",
            Self::Estop(_) => "estop",
            Self::Reset { .. } => "reset",
            Self::Manual => "manual",
        }
    }
}

/// The rule a refused request broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Refusal {
    /// Reset while running.
    ResetWhileRunning,
    /// Start while e-stopped.
    EstopLatched,
    /// Start while detached.
    DetachedLatched,
    /// Reset of an e-stop latch that named no e-stop.
    ResetNamesNoEstop,
    /// Reset of an e-stop latch that named an older (or unknown) press.
    ResetNamesAnotherEstop,
    /// Manual drive asked for while running.
    ManualFromIdleOnly,
    /// Start asked for while the operator drives.
    ManualDriveOn,
    /// Reset asked for while the operator drives.
    ResetWhileDriving,
    /// Start asked for while the measured wrench exceeds the start guard.
    Preloaded,
    /// Live asked for while a link is not ok (shadow mode, [`super::shadow`]).
    ShadowLinkNotOk,
    /// Live asked for while the robot does not report standing still.
    ShadowRobotNotStanding,
    /// Shadow entered or left while the controller commands motion.
    ShadowWhileMoving,
    /// Manual drive asked for in shadow mode.
    ManualInShadow,
}

impl Refusal {
    /// Every rule, in code order.
    pub const ALL: [Self; 13] = [
        Self::ResetWhileRunning,
        Self::EstopLatched,
        Self::DetachedLatched,
        Self::ResetNamesNoEstop,
        Self::ResetNamesAnotherEstop,
        Self::ManualFromIdleOnly,
        Self::ManualDriveOn,
        Self::ResetWhileDriving,
        Self::Preloaded,
        Self::ShadowLinkNotOk,
        Self::ShadowRobotNotStanding,
        Self::ShadowWhileMoving,
        Self::ManualInShadow,
    ];

    /// The rule, in words.
    #[must_use]
    pub fn rule(self) -> &'static str {
        match self {
            Self::ResetWhileRunning => "stop first: a reset is not allowed while running",
            Self::EstopLatched => "the e-stop is latched: reset it (naming its number) first",
            Self::DetachedLatched => "the object is detached: reset first",
            Self::ResetNamesNoEstop => {
                "a reset of an e-stop must name it: {\"estop\": N} with N the latest e-stop's seq (GET /api/state)"
            }
            Self::ResetNamesAnotherEstop => {
                "the reset names an e-stop that is not the latest: a newer e-stop must be seen before it is cleared"
            }
            Self::ManualFromIdleOnly => {
                "manual drive starts from idle only: stop first (the admittance law and manual drive never run together)"
            }
            Self::ManualDriveOn => "the operator drives the robot: stop the manual drive first",
            Self::ResetWhileDriving => {
                "stop the manual drive first: a reset is not allowed while it drives"
            }
            Self::Preloaded => {
                "the object is already pulled or turned: start only while the measured force is at most control.start_max_force_n and the torque at most control.start_max_torque_nm (started into a preload, the robot leaps)"
            }
            Self::ShadowLinkNotOk => {
                "shadow mode is left for live only while both links are ok (links.robot and links.sensor in GET /api/state)"
            }
            Self::ShadowRobotNotStanding => {
                "shadow mode is left for live only while the robot reports standing still (mode idle, force stand or walk in place, speed at most 0.05)"
            }
            Self::ShadowWhileMoving => {
                "stop first: shadow mode is entered or left only while the controller commands the robot to stand (not while running, driving or ramping down)"
            }
            Self::ManualInShadow => {
                "manual drive is refused in shadow mode: the robot is sent only the stand command, so a drive would show nothing but the keys; leave shadow first"
            }
        }
    }

    /// A small code (for lock-free outcome slots), stable within a build.
    #[must_use]
    pub fn code(self) -> u8 {
        Self::ALL.iter().position(|r| *r == self).unwrap_or(0) as u8
    }

    /// The rule of a code; `None` for an unknown code.
    #[must_use]
    pub fn from_code(code: u8) -> Option<Self> {
        Self::ALL.get(usize::from(code)).copied()
    }
}

/// A request the current state does not allow, and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("cannot {} while {}: {}", request.name(), from.as_str(), refusal.rule())]
pub struct TransitionRefused {
    /// The state it was asked in.
    pub from: ControlMode,
    /// The request.
    pub request: ControlRequest,
    /// The rule it broke.
    pub refusal: Refusal,
}

impl TransitionRefused {
    /// The rule, in words.
    #[must_use]
    pub fn rule(&self) -> &'static str {
        self.refusal.rule()
    }
}

/// The whole state machine: the state after `request` in state `from`,
/// where `latest_estop` is the number of the latest e-stop press (`None`
/// if there has been none). E-stop is allowed from everywhere; a latch is
/// left only by a reset, an e-stop latch only by one that names
/// `latest_estop`; a reset is refused while running (stop first, so the
/// robot is never brought to zero by surprise or its odometry cleared in
/// motion); no request but start leads to running. Manual drive
/// is entered from idle only (asking again while driving keeps
/// it), is never entered from running or a latch, refuses start and
/// reset, and is left by stop or an e-stop; a lost deadman lease ends it
/// in the supervisor, not here.
///
/// # Errors
/// [`TransitionRefused`] naming the rule.
pub fn transition(
    from: ControlMode,
    request: ControlRequest,
    latest_estop: Option<u64>,
) -> Result<ControlMode, TransitionRefused> {
    use ControlMode::{Detached, Estopped, Idle, Manual, Running};
    use ControlRequest::{Estop, Manual as ManualReq, Reset, Start, Stop};
    let refuse = |refusal| {
        Err(TransitionRefused {
            from,
            request,
            refusal,
        })
    };
    match (from, request) {
        (_, Estop(_)) => Ok(Estopped),
        (Idle | Running, Start) => Ok(Running),
        (Idle | Running | Manual, Stop) => Ok(Idle),
        (Estopped, Stop) => Ok(Estopped),
        (Detached, Stop) => Ok(Detached),
        (Idle | Detached, Reset { .. }) => Ok(Idle),
        (Estopped, Reset { estop: None }) => refuse(Refusal::ResetNamesNoEstop),
        (Estopped, Reset { estop: Some(n) }) if Some(n) == latest_estop => Ok(Idle),
        (Estopped, Reset { estop: Some(_) }) => refuse(Refusal::ResetNamesAnotherEstop),
        (Running, Reset { .. }) => refuse(Refusal::ResetWhileRunning),
        (Manual, Reset { .. }) => refuse(Refusal::ResetWhileDriving),
        (Estopped, Start | ManualReq) => refuse(Refusal::EstopLatched),
        (Detached, Start | ManualReq) => refuse(Refusal::DetachedLatched),
        (Idle | Manual, ManualReq) => Ok(Manual),
        (Running, ManualReq) => refuse(Refusal::ManualFromIdleOnly),
        (Manual, Start) => refuse(Refusal::ManualDriveOn),
    }
}

#[cfg(test)]
#[path = "mode_tests.rs"]
mod tests;
