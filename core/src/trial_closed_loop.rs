//! The closed-loop what-if of a simulated trial (issue 13): the embedded
//! world (robot, cup, the scripted person) resumed from its state before
//! the trial's first tick, stepped with the recorded `dt`s under the
//! commands the replayed controller gives, exactly as the sim backend
//! steps it. Unlike the open-loop replay ([`crate::trial_replay`]) the
//! cup's forces answer the robot's motion, so a barrier switched off can
//! let a held trial detach. The person is a script: it does what it did,
//! whatever the robot does (a real person would react).

use serde::{Deserialize, Serialize};

use crate::control::{ControlRequest, LinkStatus, RobotCommand, Supervisor, SupervisorInput};
use crate::plausibility::{PlausibilityGate, Verdict};
use crate::sim::SimWorld;
use crate::telemetry::{RecordContext, TelemetryRecord};
use crate::trial_log::{TrialLog, grid_time_s};
use crate::trial_record::{AppliedCommand, TrialRecord};
use crate::trial_replay::{ParamsOverride, TrialReplayError};

/// The sim backend's state before a trial's first tick (its world has not
/// stepped for that tick yet).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimStart {
    /// The tick it was taken before.
    pub seq: u64,
    /// The world.
    pub world: SimWorld,
    /// The command the backend holds (the previous tick's).
    pub command: RobotCommand,
    /// The gate's verdict on the held sample.
    pub verdict: Verdict,
}

/// Replays `trial` closed loop from `start`, handing each tick's record to
/// `sink`; `what_if` changes every parameter set as in
/// [`crate::trial_replay::replay_trial`]. With no change it reproduces a
/// trial whose world only the script drove (no hand input, no scenario
/// set during it) cell for cell.
///
/// # Errors
/// [`TrialReplayError`] as the open-loop replay.
pub fn replay_closed_loop(
    trial: &TrialRecord,
    log: &TrialLog,
    start: &SimStart,
    what_if: Option<ParamsOverride<'_>>,
    mut sink: impl FnMut(&TelemetryRecord),
) -> Result<u64, TrialReplayError> {
    trial
        .replayable()
        .map_err(TrialReplayError::NotReplayable)?;
    let change = |p| what_if.map_or(p, |f| f(p));
    let mut sup = Supervisor::resume(change(trial.params), trial.supervisor, &trial.initial)?;
    let mut world = start.world.clone();
    let mut command = start.command;
    let mut gate = PlausibilityGate::default();
    let mut verdict = start.verdict;
    let mut params_seq = trial.params_seq;
    let period_s = trial.period_ns as f64 * 1e-9;
    let mut next = 0;
    let mut ticks = 0;
    for row in &log.rows {
        while let Some(c) = trial.commands.get(next).filter(|c| c.seq <= row.seq) {
            next += 1;
            match c.command {
                AppliedCommand::Params { params } => {
                    sup.set_params(change(params))?;
                    params_seq = c.cmd_seq;
                }
                AppliedCommand::Request { request } => {
                    // As the control thread: a reset the supervisor takes
                    // also resets the world (SimBackend::reset).
                    if sup.request(request).is_ok()
                        && matches!(request, ControlRequest::Reset { .. })
                    {
                        world.reset();
                        world.set_hand_input(None);
                        command = RobotCommand::STOP;
                    }
                }
            }
        }
        let sample = world.step(command.velocity_body, row.dt_s);
        if sample.new_sample {
            verdict = gate.check_forces(&sample.f_n, &sample.u_h);
        }
        let input = SupervisorInput {
            u_h: sample.u_h,
            f: sample.f_n,
            dt_s: row.dt_s,
            detached: sample.detached,
            sensor_link: LinkStatus::Ok,
            robot_link: LinkStatus::Ok,
            sensor_verdict: verdict,
            skipped_periods: row.skipped,
        };
        let out = sup.tick(&input);
        command = out.command;
        let mut record = TelemetryRecord::new(
            &out,
            sup.params(),
            &RecordContext {
                seq: row.seq,
                period_s,
                robot_pose: sample.robot_pose,
                sample_fresh: sample.new_sample,
                estop: sup.latest_estop(),
                params_seq,
                verdict: input.verdict_in_effect(),
                skipped: row.skipped,
                cup_detached: sample.detached,
                ..RecordContext::default()
            },
        );
        record.t = grid_time_s(row.seq, 0, trial.period_ns);
        sink(&record);
        ticks += 1;
    }
    Ok(ticks)
}
