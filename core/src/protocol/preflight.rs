//! The pre-flight's wire types: `tandem doctor --json` prints a
//! [`PreflightReport`]; `GET /api/preflight` answers a [`PreflightReply`]
//! (the report and the Start gate around it); `POST
//! /api/preflight/override` takes an [`OverrideBody`]. The judging that
//! fills them is [`crate::preflight`].

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How one check came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CheckStatus {
    /// Measured and within its limit.
    Pass,
    /// Measured and outside its limit: the hint says what to do.
    Fail,
    /// Not measurable because an earlier check failed (the hint names it).
    Skipped,
}

/// One row of the pre-flight table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PreflightCheck {
    /// The check's name (`robot_link`, `sensor_rate`, `loop`, …).
    pub name: String,
    /// What was measured, in words with units.
    pub value: String,
    /// The limit it is held to.
    pub limit: String,
    /// It passed (a skipped check did not).
    pub ok: bool,
    /// Passed, failed or skipped.
    pub status: CheckStatus,
    /// What to do about a failure; empty when it passed.
    pub hint: String,
}

/// A whole pre-flight: every check, in the order they run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PreflightReport {
    /// Every check passed.
    pub ok: bool,
    /// The first check that did not pass (`null` when all did).
    pub first_failed: Option<String>,
    /// The checks.
    pub checks: Vec<PreflightCheck>,
}

impl PreflightReport {
    /// The report of `checks`: ok only if every one passed.
    #[must_use]
    pub fn of(checks: Vec<PreflightCheck>) -> Self {
        let first_failed = checks.iter().find(|c| !c.ok).map(|c| c.name.clone());
        Self {
            ok: first_failed.is_none(),
            first_failed,
            checks,
        }
    }

    /// The check named `name`.
    #[must_use]
    pub fn check(&self, name: &str) -> Option<&PreflightCheck> {
        self.checks.iter().find(|c| c.name == name)
    }
}

/// A failed check the operator chose to go on without, and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OverrideBody {
    /// The failed check's name, as the last pre-flight or sign check
    /// reported it, or `sign_check` for the whole sign check (a bench
    /// without a person at the object).
    #[schemars(length(min = 1, max = 64))]
    pub check: String,
    /// Why it is safe to go on: recorded in every later trial's events.
    #[schemars(length(min = 1, max = 200))]
    pub reason: String,
}

/// `GET /api/preflight`: the last pre-flight of this server and what it
/// means for Start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PreflightReply {
    /// The backend holds Start until the pre-flight passed (`go1`); the
    /// simulator never does.
    pub required: bool,
    /// A live Start is allowed now: not required, or both the pre-flight
    /// and the sign check have passed in this server's life (or every
    /// check they failed is overridden).
    pub start_allowed: bool,
    /// Why a live Start is held, naming the check and what to do (`null`
    /// when it is allowed).
    pub held: Option<String>,
    /// The last pre-flight of this server's life (`null` before the first).
    pub report: Option<PreflightReport>,
    /// The last finished sign check (`null` before the first; its progress
    /// is `GET /api/sign-check`).
    pub sign_check: Option<PreflightReport>,
    /// The overrides in force, in the order they were made.
    pub overrides: Vec<OverrideBody>,
}
