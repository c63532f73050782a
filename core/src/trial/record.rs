//! What a live trial is, besides its rows: `NAME.trial.json`.
//! Its labels, where it ran, the parameters and the supervisor's whole
//! state before its first tick, every command the loop applied during it
//! with the tick that applied it, its events, the loop's statistics and
//! the trial's metrics. With the trial's CSV it is everything
//! [`crate::trial::replay`] needs to reproduce the trial cell for cell.

use serde::{Deserialize, Serialize};

use crate::control::{ControlRequest, SupervisorConfig, SupervisorSnapshot};
use crate::effort::EffortMetrics;
use crate::params::Params;
use crate::protocol::trial::TrialLabels;
use crate::trial::recording::TrialEvent;

/// `format` of every trial file.
pub const TRIAL_FORMAT: &str = "tandem-trial";

/// `version` of the trial file this build writes: 2 carries the
/// controller's estimators in `initial` (the predictor and the online
/// estimate), so a trial started without a reset replays exactly.
pub const TRIAL_VERSION: u32 = 2;

/// The oldest version this build replays: a version-1 file lacks the
/// estimators, so only its trials that started at rest (after a reset)
/// replay, and the others are refused by name.
pub const OLDEST_REPLAYABLE_VERSION: u32 = 1;

/// A command the loop applied at a tick boundary, before the tick ran.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum AppliedCommand {
    /// A whole parameter set swapped in.
    Params {
        /// The set.
        params: Params,
    },
    /// An operator request the supervisor accepted (refused ones change
    /// nothing and are not listed). An e-stop seen through the e-stop word
    /// is an `estop` request too.
    Request {
        /// The request.
        request: ControlRequest,
    },
}

/// One applied command and when.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TimedCommand {
    /// Grid index of the tick it was applied before.
    pub seq: u64,
    /// The operator command's sequence number (0 for an e-stop seen
    /// through the e-stop word, or the loop's own).
    pub cmd_seq: u64,
    /// What.
    #[serde(flatten)]
    pub command: AppliedCommand,
}

/// The software that wrote the trial.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Software {
    /// The package version.
    pub version: String,
    /// The git commit it was built from, when built from a checkout.
    pub commit: Option<String>,
}

/// The loop over the trial, from its records.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TrialLoopStats {
    /// Records in the trial (its CSV rows).
    pub ticks: u64,
    /// Grid periods skipped by late wake-ups (no tick ran in them).
    pub skipped_periods: u64,
    /// Ticks that came after skipped periods.
    pub late_ticks: u64,
    /// Records missing from the stream that no skip explains (the record
    /// ring or the recorder's channel overflowed): a trial with any is not
    /// replayable.
    pub records_lost: u64,
    /// Longest tick dt (s).
    pub max_dt_s: f64,
    /// Ticks whose dt exceeded the nominal period (late ticks, capped or
    /// not).
    pub long_ticks: u64,
    /// Commands past the file's bound (`[recordings] max_trial_commands`):
    /// counted, not listed. A trial with any is not replayable.
    #[serde(default)]
    pub commands_dropped: u64,
    /// Events past the file's bound: counted, not listed (the MCAP's
    /// `/events` and `NAME.events.jsonl` hold them all).
    #[serde(default)]
    pub events_dropped: u64,
}

/// What a recording is of.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum TrialKind {
    /// A start … stop of the admittance law: a trial of the controller.
    #[default]
    Admittance,
    /// A manual drive: the operator positioning the robot,
    /// kept on file; there is no controller to replay.
    Manual,
}

impl TrialKind {
    /// The kind of a trial that begins with a record in `mode`.
    #[must_use]
    pub fn of(mode: crate::control::ControlMode) -> Self {
        if mode == crate::control::ControlMode::Manual {
            Self::Manual
        } else {
            Self::Admittance
        }
    }

    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Admittance => "admittance",
            Self::Manual => "manual",
        }
    }
}

/// `NAME.trial.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TrialRecord {
    /// Always [`TRIAL_FORMAT`].
    pub format: String,
    /// [`TRIAL_VERSION`] when written.
    pub version: u32,
    /// The trial's file stem.
    pub name: String,
    /// A trial of the controller, or a manual drive (absent in files of
    /// versions that had no manual drive: `admittance`).
    #[serde(default)]
    pub kind: TrialKind,
    /// A trial in shadow mode: the controller ran on the live sensor and
    /// robot state, its commands are the rows' `v`, and the robot was sent
    /// only the stand command (absent in files before shadow mode: live).
    /// Shadow changes only while the controller commands stand, so a
    /// trial is all shadow or all live.
    #[serde(default)]
    pub shadow: bool,
    /// Subject, condition and notes in force when it started.
    pub labels: TrialLabels,
    /// `sim` or `go1`.
    pub backend: String,
    /// What wrote it.
    pub software: Software,
    /// Wall-clock start, UTC, RFC 3339 (`2026-12-16T23:10:27Z`).
    pub started_utc: String,
    /// The loop's grid period (ns).
    pub period_ns: u64,
    /// Grid index of the trial's first tick: trial time is
    /// (seq − first_seq) · period.
    pub first_seq: u64,
    /// The parameters in force before the first tick (before its commands).
    pub params: Params,
    /// The sequence number of the command that carried `params` (0: the
    /// set the server started with); records carry it as `params_seq`.
    pub params_seq: u64,
    /// The supervisor's settings.
    pub supervisor: SupervisorConfig,
    /// The supervisor's state before the first tick's commands.
    pub initial: SupervisorSnapshot,
    /// Every command the loop applied during the trial, in order.
    pub commands: Vec<TimedCommand>,
    /// Every parameter change and toggle, request, mode change, fault and
    /// the detachment, in order (the MCAP's `/events`).
    pub events: Vec<TrialEvent>,
    /// The simulated person's scenario, if one was set (sim).
    pub scenario: Option<serde_json::Value>,
    /// Sim: the backend's whole state before the first tick
    /// ([`crate::trial::closed_loop::SimStart`]), for the closed-loop
    /// what-if; `null` on the go1 backend.
    #[serde(default)]
    pub sim_start: Option<serde_json::Value>,
    /// The calibration in force (go1).
    pub calibration: Option<serde_json::Value>,
    /// The loop over the trial.
    #[serde(rename = "loop")]
    pub loop_stats: TrialLoopStats,
    /// Human-effort metrics over the trial.
    pub metrics: Option<EffortMetrics>,
    /// The trial has ended and this file is final; `false` while it runs
    /// (the file is rewritten every few seconds) or after a crash.
    pub complete: bool,
    /// The recorder stopped writing this trial (a full disk, a lost
    /// mount): why, and up to when its files hold every tick.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recording_failed: Option<RecordingFailure>,
}

/// Why and when a trial's recording ended before the trial did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct RecordingFailure {
    /// The error, as the OS gave it (`No space left on device`).
    pub reason: String,
    /// Trial time (s) of the tick whose write failed.
    pub failed_at_s: f64,
    /// Trial time (s) up to which the files hold every tick: the last
    /// flush that succeeded (rows after it may be partly there).
    pub whole_until_s: f64,
}

impl TrialRecord {
    /// Whether [`crate::trial::replay`] can reproduce the trial: a known
    /// format and version, and no record lost.
    ///
    /// # Errors
    /// Why not, in words.
    pub fn replayable(&self) -> Result<(), String> {
        if self.format != TRIAL_FORMAT
            || !(OLDEST_REPLAYABLE_VERSION..=TRIAL_VERSION).contains(&self.version)
        {
            return Err(format!(
                "`format` {:?} version {}: this build replays {TRIAL_FORMAT:?} versions {OLDEST_REPLAYABLE_VERSION}..={TRIAL_VERSION}",
                self.format, self.version
            ));
        }
        if self.version < TRIAL_VERSION
            && self.initial.controller != crate::admittance::ControllerState::default()
        {
            return Err(format!(
                "`version` {}: the trial started without a reset (`initial.controller` not at rest), and files of that version do not carry the predictor and the online estimate it started with, so its ticks cannot be replayed",
                self.version
            ));
        }
        if self.loop_stats.records_lost > 0 {
            return Err(format!(
                "`loop.records_lost` = {}: records are missing from the log, so its ticks cannot be replayed",
                self.loop_stats.records_lost
            ));
        }
        if self.loop_stats.commands_dropped > 0 {
            return Err(format!(
                "`loop.commands_dropped` = {}: the trial had more commands than its file lists ([recordings] max_trial_commands), so its parameter changes cannot all be replayed; the MCAP's /events has every one",
                self.loop_stats.commands_dropped
            ));
        }
        if self.period_ns == 0 {
            return Err("`period_ns` = 0: must be at least 1".to_owned());
        }
        if self.kind == TrialKind::Manual {
            return Err(
                "`kind` = manual: a manual drive follows the operator's messages, which are not recorded as inputs; it is on file, not replayable"
                    .to_owned(),
            );
        }
        Ok(())
    }
}
