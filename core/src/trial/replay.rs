//! Exact replay of a live trial: the supervisor resumed from
//! the state the trial's file recorded before its first tick, every
//! applied command re-applied before the tick that applied it live, and
//! each tick fed what the live tick saw (held sample, dt, verdict, links,
//! skipped periods, the backend's detachment signal) from the trial's
//! CSV. The same code on the same inputs: every recomputed cell (v, pose,
//! P, ζ, W, E, f_v, mode, fault, the latch…) equals the live one as text.
//!
//! With other parameters it is a what-if: the same inputs through other
//! gains. It is open loop — the inputs are what the person and the world
//! did with the robot as it moved then, not what they would have done
//! with the robot the what-if describes (the person would have reacted
//! differently; a turn the barrier would have made changes the forces).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::control::{ControlMode, ControlRequest, Supervisor, SupervisorInput, TransitionRefused};
use crate::params::{ParamError, Params};
use crate::telemetry::{RecordContext, TelemetryRecord};
use crate::trial::log::{TrialInputRow, TrialLog, grid_time_s};
use crate::trial::record::{AppliedCommand, TrialRecord};

/// Why a trial does not replay.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrialReplayError {
    /// The trial file says it cannot be replayed.
    #[error("the trial cannot be replayed: {0}")]
    NotReplayable(String),
    /// A parameter set (recorded, or with the what-if's changes) breaks
    /// its rule.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A recorded request was refused where the live loop accepted it:
    /// the log and the file do not belong together.
    #[error("tick {seq}: the recorded `{request}` is refused in replay ({refusal})")]
    Diverged {
        /// The tick.
        seq: u64,
        /// The request's name.
        request: &'static str,
        /// The rule.
        refusal: &'static str,
    },
}

/// How parameters differ in a what-if: applied over every recorded set.
pub type ParamsOverride<'a> = &'a dyn Fn(Params) -> Params;

/// Replays `log` from `trial`, handing each tick's record to `sink`, and
/// returns the ticks run. `what_if` changes every parameter set (the
/// recorded one at the start and each later one); `None` replays exactly.
///
/// In a what-if a request the changed run refuses (a start after a
/// detachment the recording did not have) is skipped, as the live loop
/// would have refused it.
///
/// # Errors
/// [`TrialReplayError`], before any record when the file or a parameter
/// set is refused.
pub fn replay_trial(
    trial: &TrialRecord,
    log: &TrialLog,
    what_if: Option<ParamsOverride<'_>>,
    mut sink: impl FnMut(&TelemetryRecord),
) -> Result<u64, TrialReplayError> {
    let mut resumed = Resumed::new(trial, what_if, what_if.is_none())?;
    for row in &log.rows {
        resumed.apply_commands(row.seq)?;
        let input = input_of(row);
        sink(&resumed.tick(
            row.seq,
            &input,
            RecordContext {
                sensor_link: row.sensor_link,
                robot_link: row.robot_link,
                sample_fresh: row.sample_fresh,
                // Measured live, not computed: carried over.
                robot_velocity: row.robot_velocity,
                sample_age: row.sample_age_s,
                state_age: row.state_age_s,
                ..RecordContext::default()
            },
        ));
    }
    Ok(resumed.ticks)
}

/// A supervisor resumed from a trial's file, re-applying its commands at
/// their ticks and ticking as the live loop did: the part the open-loop
/// replay and the closed-loop what-if ([`crate::trial::closed_loop`])
/// share.
pub(crate) struct Resumed<'a> {
    sup: Supervisor,
    trial: &'a TrialRecord,
    what_if: Option<ParamsOverride<'a>>,
    /// A refused recorded request is an error (an exact replay), not
    /// skipped (a what-if, where the changed run may refuse it).
    strict: bool,
    next: usize,
    params_seq: u64,
    /// Ticks run.
    pub(crate) ticks: u64,
}

impl<'a> Resumed<'a> {
    /// The supervisor as it was before the trial's first tick.
    pub(crate) fn new(
        trial: &'a TrialRecord,
        what_if: Option<ParamsOverride<'a>>,
        strict: bool,
    ) -> Result<Self, TrialReplayError> {
        trial
            .replayable()
            .map_err(TrialReplayError::NotReplayable)?;
        let params = what_if.map_or(trial.params, |f| f(trial.params));
        Ok(Self {
            sup: Supervisor::resume(params, trial.supervisor, &trial.initial)?,
            trial,
            what_if,
            strict,
            next: 0,
            params_seq: trial.params_seq,
            ticks: 0,
        })
    }

    /// Applies the recorded commands up to tick `seq`, as the live loop
    /// applied them before that tick; returns whether a reset was taken
    /// (the loop then resets its backend too).
    pub(crate) fn apply_commands(&mut self, seq: u64) -> Result<bool, TrialReplayError> {
        let mut reset = false;
        while let Some(c) = self.trial.commands.get(self.next).filter(|c| c.seq <= seq) {
            self.next += 1;
            match c.command {
                AppliedCommand::Params { params } => {
                    self.sup
                        .set_params(self.what_if.map_or(params, |f| f(params)))?;
                    self.params_seq = c.cmd_seq;
                }
                AppliedCommand::Request { request } => match self.sup.request(request) {
                    Ok(_) => reset |= matches!(request, ControlRequest::Reset { .. }),
                    Err(e) if self.strict => return Err(diverged(seq, request, &e)),
                    Err(_) => {}
                },
            }
        }
        Ok(reset)
    }

    /// Ticks with `input` and returns the record, as the live loop makes
    /// it; `ctx` gives what the backend reports (links, freshness, pose).
    pub(crate) fn tick(
        &mut self,
        seq: u64,
        input: &SupervisorInput,
        ctx: RecordContext,
    ) -> TelemetryRecord {
        let out = self.sup.tick(input);
        let mut record = TelemetryRecord::new(
            &out,
            self.sup.params(),
            &RecordContext {
                seq,
                period_s: self.trial.period_ns as f64 * 1e-9,
                estop: self.sup.latest_estop(),
                params_seq: self.params_seq,
                verdict: input.verdict_in_effect(),
                skipped: input.skipped_periods,
                cup_detached: input.detached,
                shadow: self.trial.shadow,
                ..ctx
            },
        );
        record.t = grid_time_s(seq, 0, self.trial.period_ns);
        self.ticks += 1;
        record
    }
}

fn diverged(seq: u64, request: ControlRequest, e: &TransitionRefused) -> TrialReplayError {
    TrialReplayError::Diverged {
        seq,
        request: request.name(),
        refusal: e.rule(),
    }
}

/// The supervisor's input of a recorded tick.
#[must_use]
pub fn input_of(row: &TrialInputRow) -> SupervisorInput {
    SupervisorInput {
        u_h: row.u_h,
        f: row.f,
        dt_s: row.dt_s,
        detached: row.cup_detached,
        sensor_link: row.sensor_link,
        robot_link: row.robot_link,
        sensor_verdict: row.verdict,
        skipped_periods: row.skipped,
        // Recorded as the tick's fault; hidden only by a worse one, which
        // the replay raises again anyway.
        recording_failed: row.fault == Some(crate::control::Fault::RecordingFailed),
        // Trials are start … stop of the admittance law: no drive.
        drive: None,
    }
}

/// One side of a what-if: the outcomes of a run of records.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Outcome {
    /// E at the end (J).
    pub energy_j: f64,
    /// The object left the cup (the latch).
    pub detached: bool,
    /// When (trial time, s), exact grid time.
    pub detached_at_s: Option<f64>,
    /// Lowest f_m (N).
    pub min_f_m_n: f64,
    /// Largest tick-to-tick change of the commanded velocity, |Δv| over
    /// (v_x, v_y) (m/s).
    pub max_dv_xy: f64,
    /// Largest tick-to-tick |Δω| (rad/s).
    pub max_domega: f64,
    /// Ticks spent e-stopped, detached or idle after the first running one.
    pub ticks_not_running: u64,
}

/// Accumulates an [`Outcome`] over records.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OutcomeAccumulator {
    out: Outcome,
    first_seq: Option<u64>,
    last_v: Option<[f64; 3]>,
    period_ns: u64,
    seen: bool,
}

impl OutcomeAccumulator {
    /// An empty accumulator on a grid of `period_ns`.
    #[must_use]
    pub fn new(period_ns: u64) -> Self {
        Self {
            out: Outcome {
                min_f_m_n: f64::INFINITY,
                ..Outcome::default()
            },
            period_ns,
            ..Self::default()
        }
    }

    /// Adds one record.
    pub fn push(&mut self, r: &TelemetryRecord) {
        let first = *self.first_seq.get_or_insert(r.seq);
        self.seen = true;
        self.out.energy_j = r.energy;
        self.out.min_f_m_n = self.out.min_f_m_n.min(r.f_m);
        if r.detached && !self.out.detached {
            self.out.detached = true;
            self.out.detached_at_s = Some(grid_time_s(r.seq, first, self.period_ns));
        }
        if let Some(last) = self.last_v {
            let dxy = (r.v[0] - last[0]).hypot(r.v[1] - last[1]);
            self.out.max_dv_xy = self.out.max_dv_xy.max(dxy);
            self.out.max_domega = self.out.max_domega.max((r.v[2] - last[2]).abs());
        }
        self.last_v = Some(r.v);
        if r.control != ControlMode::Running {
            self.out.ticks_not_running += 1;
        }
    }

    /// The outcome so far.
    #[must_use]
    pub fn finish(&self) -> Outcome {
        let mut out = self.out;
        if !self.seen {
            out.min_f_m_n = 0.0;
        }
        out
    }
}

/// What `tandem replay --trial` prints for a what-if.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct WhatIf {
    /// The trial as recorded.
    pub recorded: Outcome,
    /// The same inputs with the changed parameters.
    pub replayed: Outcome,
    /// Largest |v_replayed − v_recorded| over (v_x, v_y) at one tick (m/s).
    pub max_v_difference_xy: f64,
    /// Largest |ω_replayed − ω_recorded| at one tick (rad/s).
    pub max_omega_difference: f64,
    /// The inputs are the recording's, not what the person and the world
    /// would have done with the changed robot (a go1 trial, or a sim trial
    /// without its world's start state).
    pub open_loop: bool,
    /// A sim trial: the world (robot, cup, scripted person) was stepped
    /// under the replayed commands ([`crate::trial::closed_loop`]).
    pub closed_loop: bool,
    /// Closed loop: whether the unchanged replay reproduced every cell of
    /// the recording (false when the world was driven by more than the
    /// script during the trial: a hand input, a scenario set).
    pub closed_loop_reproduces_recording: Option<bool>,
}

#[cfg(test)]
#[path = "replay_tests.rs"]
mod tests;
