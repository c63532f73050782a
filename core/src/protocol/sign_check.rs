//! The sign check's wire types: `GET`, `POST` and `DELETE
//! /api/sign-check` answer a [`SignCheckReply`] (where the guided steps
//! stand and, once done, the verdict); `tandem sign-check` prints it. The
//! judging is [`crate::preflight::sign_check`].

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::preflight::PreflightReport;

/// One guided step, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SignStep {
    /// Nobody touches the object: the chambers' baseline.
    Rest,
    /// The person pushes the object forward, away from the robot.
    PushForward,
    /// The person pulls the object to the robot's left.
    PullLeft,
    /// The person twists the object clockwise, seen from above.
    TwistClockwise,
}

impl SignStep {
    /// Every step, in order.
    pub const ALL: [Self; 4] = [
        Self::Rest,
        Self::PushForward,
        Self::PullLeft,
        Self::TwistClockwise,
    ];

    /// What the person is asked to do, in words the dashboard and the CLI
    /// show.
    #[must_use]
    pub fn prompt(self) -> &'static str {
        match self {
            Self::Rest => "let go of the object and keep still",
            Self::PushForward => {
                "push the object forward (away from the robot, about 10 N) and hold"
            }
            Self::PullLeft => "pull the object to the robot's left and hold",
            Self::TwistClockwise => "twist the object clockwise (seen from above) and hold",
        }
    }
}

/// Where a sign check stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SignCheckPhase {
    /// None has run in this server's life.
    NotRun,
    /// Guiding the person through the steps.
    Running,
    /// Every check passed: Start is no longer held by the sign check.
    Passed,
    /// A check failed: the report names it and the likely cause.
    Failed,
    /// Ended before its last step (cancelled, the shadow trial stopped, a
    /// fault): nothing was judged.
    Aborted,
}

/// `GET /api/sign-check`: the guided steps' progress and the verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SignCheckReply {
    /// Where it stands.
    pub phase: SignCheckPhase,
    /// The step in progress (`null` unless running).
    pub step: Option<SignStep>,
    /// What the person is asked to do now (empty unless running).
    pub prompt: String,
    /// The step's number, from 1 (0 unless running).
    pub step_number: u32,
    /// How many steps there are.
    pub steps: u32,
    /// How long the current step has held its force, s.
    pub held_s: f64,
    /// How long each step must hold, s.
    pub hold_s: f64,
    /// How long the current step has waited, s (it ends unanswered at
    /// `step_timeout_s`).
    pub step_elapsed_s: f64,
    /// When a step ends unanswered, s.
    pub step_timeout_s: f64,
    /// The checks of the last finished sign check (`null` before one).
    pub report: Option<PreflightReport>,
    /// Why the last one ended early (`null` unless aborted).
    pub aborted_because: Option<String>,
    /// A live Start is allowed now, by the pre-flight and the sign check
    /// together (as `GET /api/preflight` says, without running it again).
    pub start_allowed: bool,
    /// Why a live Start is held (`null` when it is not).
    pub held: Option<String>,
}
