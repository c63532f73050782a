//! The closed-loop what-if of a simulated trial: the embedded
//! world (robot, cup, the scripted person) resumed from its state before
//! the trial's first tick, stepped with the recorded `dt`s under the
//! commands the replayed controller gives, exactly as the sim backend
//! steps it. Unlike the open-loop replay ([`crate::trial::replay`]) the
//! cup's forces answer the robot's motion, so a barrier switched off can
//! let a held trial detach. The person is a script: it does what it did,
//! whatever the robot does (a real person would react).

use serde::{Deserialize, Serialize};

use crate::control::{LinkStatus, RobotCommand, SupervisorInput};
use crate::mighty::plausibility::{PlausibilityGate, Verdict};
use crate::sim::SimWorld;
use crate::telemetry::{RecordContext, TelemetryRecord};
use crate::trial::log::TrialLog;
use crate::trial::record::TrialRecord;
use crate::trial::replay::{ParamsOverride, Resumed, TrialReplayError};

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
/// [`crate::trial::replay::replay_trial`]. With no change it reproduces a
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
    let mut resumed = Resumed::new(trial, what_if, false)?;
    let mut world = start.world.clone();
    // The velocity the world steps under: the command the backend holds.
    let mut v = start.command.velocity_body;
    let mut gate = PlausibilityGate::default();
    let mut verdict = start.verdict;
    for row in &log.rows {
        // As the control thread: a reset the supervisor takes also resets
        // the world (SimBackend::reset).
        if resumed.apply_commands(row.seq)? {
            world.reset();
            world.set_hand_input(None);
            v = RobotCommand::STOP.velocity_body;
        }
        let sample = world.step(v, row.dt_s);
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
            recording_failed: row.fault == Some(crate::control::Fault::RecordingFailed),
            // Trials are start … stop of the admittance law: no drive.
            drive: None,
        };
        let record = resumed.tick(
            row.seq,
            &input,
            RecordContext {
                robot_pose: sample.robot_pose,
                sample_fresh: sample.new_sample,
                // As the sim backend reports them.
                robot_velocity: sample.robot_velocity,
                sample_age: Some(sample.sample_age_s()),
                state_age: Some(0.0),
                ..RecordContext::default()
            },
        );
        v = record.v;
        sink(&record);
    }
    Ok(resumed.ticks)
}
