//! The control state machine: four states, four requests, one table.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The controller's state as the API and telemetry report it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControlMode {
    /// Not following the person; the command ramps to (or is) zero.
    #[default]
    Idle,
    /// The admittance law drives the robot.
    Running,
    /// Zero velocity, latched until a reset.
    Estopped,
    /// The object left the cup: zero velocity, latched until a reset.
    Detached,
}

impl ControlMode {
    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Idle => "idle",
            Self::Running => "running",
            Self::Estopped => "estopped",
            Self::Detached => "detached",
        }
    }

    /// Whether the state latches zero velocity until a reset.
    #[must_use]
    pub fn is_latched(self) -> bool {
        matches!(self, Self::Estopped | Self::Detached)
    }
}

/// What an operator (the API) can ask of the control loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControlRequest {
    /// Follow the person (from idle).
    Start,
    /// Ramp the command to zero and go idle.
    Stop,
    /// Zero velocity at the next tick, latched.
    Estop,
    /// Clear a latch and the controller state (v, E, pose); from idle,
    /// e-stopped or detached.
    Reset,
}

/// A request the current state does not allow, and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("cannot {request:?} while {from:?}: {rule}")]
pub struct TransitionRefused {
    /// The state it was asked in.
    pub from: ControlMode,
    /// The request.
    pub request: ControlRequest,
    /// The rule, in words.
    pub rule: &'static str,
}

/// The whole state machine: the state after `request` in state `from`.
/// E-stop is allowed from everywhere; a latch is left only by a reset;
/// a reset is refused while running (stop first, so the robot is never
/// brought to zero by surprise or its odometry cleared in motion).
///
/// # Errors
/// [`TransitionRefused`] naming the rule.
pub fn transition(
    from: ControlMode,
    request: ControlRequest,
) -> Result<ControlMode, TransitionRefused> {
    use ControlMode::{Detached, Estopped, Idle, Running};
    use ControlRequest::{Estop, Reset, Start, Stop};
    let refuse = |rule| {
        Err(TransitionRefused {
            from,
            request,
            rule,
        })
    };
    match (from, request) {
        (_, Estop) => Ok(Estopped),
        (Idle | Running, Start) => Ok(Running),
        (Idle | Running, Stop) => Ok(Idle),
        (Estopped, Stop) => Ok(Estopped),
        (Detached, Stop) => Ok(Detached),
        (Idle | Estopped | Detached, Reset) => Ok(Idle),
        (Running, Reset) => refuse("stop first: a reset is not allowed while running"),
        (Estopped, Start) => refuse("the e-stop is latched: reset first"),
        (Detached, Start) => refuse("the object is detached: reset first"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ControlMode::*;
    use ControlRequest::*;

    #[test]
    fn the_table() {
        let ok = |from, req, to| assert_eq!(transition(from, req), Ok(to), "{from:?} {req:?}");
        let no = |from, req| assert!(transition(from, req).is_err(), "{from:?} {req:?}");
        for from in [Idle, Running, Estopped, Detached] {
            ok(from, Estop, Estopped);
        }
        ok(Idle, Start, Running);
        ok(Running, Start, Running);
        ok(Running, Stop, Idle);
        ok(Idle, Stop, Idle);
        ok(Estopped, Stop, Estopped);
        ok(Detached, Stop, Detached);
        ok(Idle, Reset, Idle);
        ok(Estopped, Reset, Idle);
        ok(Detached, Reset, Idle);
        no(Running, Reset);
        no(Estopped, Start);
        no(Detached, Start);
    }

    #[test]
    fn names() {
        assert_eq!(
            serde_json::to_string(&Estopped).expect("ser"),
            "\"estopped\""
        );
        for m in [Idle, Running, Estopped, Detached] {
            assert_eq!(
                serde_json::to_string(&m).expect("ser"),
                format!("\"{}\"", m.as_str())
            );
        }
        assert!(Estopped.is_latched() && Detached.is_latched());
        assert!(!Idle.is_latched() && !Running.is_latched());
    }
}
