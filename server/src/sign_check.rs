//! The sign check as it runs in the server: a task on the streaming
//! workers reads the loop's records off the telemetry broadcast, feeds the
//! pure [`SignCheck`], publishes its progress here for `GET
//! /api/sign-check`, and files the verdict on the pre-flight board, whose
//! Start gate reads it. It only reads: the loop runs a shadow trial
//! throughout (the robot is sent the stand command), and the check ends,
//! judging nothing, as soon as a record shows anything else.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use tandem_core::control::ControlMode;
use tandem_core::mighty::WrenchMap;
use tandem_core::preflight::sign_check::{SignCheck, SignCheckConfig, SignProgress, SignSample};
use tandem_core::protocol::preflight::PreflightReport;
use tandem_core::protocol::sign_check::{SignCheckPhase, SignCheckReply, SignStep};
use tandem_core::telemetry::TelemetryRecord;
use tokio::sync::broadcast::{self, error::RecvError};

use crate::preflight_board::PreflightBoard;
use crate::telemetry::TelemetryBatch;

#[derive(Debug)]
struct RunState {
    /// Bumped by each start and cancel: a task whose number is old stops.
    generation: u64,
    phase: SignCheckPhase,
    step: Option<(SignStep, f64, f64)>,
    report: Option<PreflightReport>,
    aborted_because: Option<String>,
}

/// The sign check's progress, shared as `Arc<SignCheckRun>`.
#[derive(Debug)]
pub struct SignCheckRun {
    config: SignCheckConfig,
    state: Mutex<RunState>,
}

impl Default for SignCheckRun {
    fn default() -> Self {
        Self::new(SignCheckConfig::default())
    }
}

impl SignCheckRun {
    /// Nothing run yet, with `config`'s thresholds.
    #[must_use]
    pub fn new(config: SignCheckConfig) -> Self {
        Self {
            config,
            state: Mutex::new(RunState {
                generation: 0,
                phase: SignCheckPhase::NotRun,
                step: None,
                report: None,
                aborted_because: None,
            }),
        }
    }

    fn lock(&self) -> MutexGuard<'_, RunState> {
        // Each write is a few assignments: a panic leaves nothing half.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Where it stands.
    #[must_use]
    pub fn reply(&self) -> SignCheckReply {
        let s = self.lock();
        let (step, held_s, step_elapsed_s) = match s.step {
            Some((step, held, elapsed)) if s.phase == SignCheckPhase::Running => {
                (Some(step), held, elapsed)
            }
            _ => (None, 0.0, 0.0),
        };
        SignCheckReply {
            phase: s.phase,
            step,
            prompt: step.map(SignStep::prompt).unwrap_or_default().to_owned(),
            step_number: step.map_or(0, |st| {
                let k = SignStep::ALL.iter().position(|x| *x == st).unwrap_or(0);
                u32::try_from(k + 1).unwrap_or(0)
            }),
            steps: u32::try_from(SignStep::ALL.len()).unwrap_or(0),
            held_s,
            hold_s: self.config.hold_s,
            step_elapsed_s,
            step_timeout_s: self.config.step_timeout_s,
            report: s.report.clone(),
            aborted_because: s.aborted_because.clone(),
            // The gate is the pre-flight board's; the operator layer fills it in.
            start_allowed: true,
            held: None,
        }
    }

    /// Begins a run: its generation, or `None` when one is running.
    pub fn begin(&self) -> Option<u64> {
        let mut s = self.lock();
        if s.phase == SignCheckPhase::Running {
            return None;
        }
        s.generation += 1;
        s.phase = SignCheckPhase::Running;
        s.step = Some((SignStep::Rest, 0.0, 0.0));
        s.aborted_because = None;
        Some(s.generation)
    }

    /// Ends the running check unjudged; whether one was running.
    pub fn cancel(&self, why: &str) -> bool {
        let mut s = self.lock();
        if s.phase != SignCheckPhase::Running {
            return false;
        }
        s.generation += 1;
        s.phase = SignCheckPhase::Aborted;
        s.aborted_because = Some(why.to_owned());
        true
    }

    /// Ends run `generation` unjudged (if it is still the current one).
    fn abort(&self, generation: u64, why: String) {
        let mut s = self.lock();
        if s.generation == generation && s.phase == SignCheckPhase::Running {
            s.phase = SignCheckPhase::Aborted;
            s.aborted_because = Some(why);
        }
    }

    /// Publishes run `generation`'s progress; false once it is not current.
    fn progress(&self, generation: u64, step: SignStep, held_s: f64, elapsed_s: f64) -> bool {
        let mut s = self.lock();
        if s.generation != generation {
            return false;
        }
        s.step = Some((step, held_s, elapsed_s));
        true
    }

    /// Files run `generation`'s verdict; false (and nothing filed) once it
    /// is not current.
    fn finish(&self, generation: u64, report: PreflightReport) -> bool {
        let mut s = self.lock();
        if s.generation != generation {
            return false;
        }
        s.phase = if report.ok {
            SignCheckPhase::Passed
        } else {
            SignCheckPhase::Failed
        };
        s.report = Some(report);
        true
    }
}

/// The record as the sign check reads it.
fn sample(r: &TelemetryRecord) -> SignSample {
    SignSample {
        t: r.t,
        u_h: r.u_h,
        f: r.f,
        v: r.v,
    }
}

/// Why a record ends the check, if it does: anything but a running
/// shadow trial.
fn interrupted(r: &TelemetryRecord) -> Option<String> {
    if !r.shadow {
        return Some("the loop left shadow mode".to_owned());
    }
    if r.control != ControlMode::Running {
        return Some(format!(
            "the shadow trial ended: the loop is {}",
            r.control.as_str()
        ));
    }
    None
}

/// Runs check `generation` on the loop's records until it ends.
pub async fn drive(
    run: Arc<SignCheckRun>,
    generation: u64,
    mut records: broadcast::Receiver<Arc<TelemetryBatch>>,
    board: Arc<PreflightBoard>,
) {
    let mut check = SignCheck::new(run.config, WrenchMap::default());
    loop {
        let batch = match records.recv().await {
            Ok(batch) => batch,
            // A slow reader loses records, not the check: the steps
            // count time held, and the next records carry on.
            Err(RecvError::Lagged(_)) => continue,
            Err(RecvError::Closed) => {
                run.abort(generation, "the telemetry stream ended".to_owned());
                return;
            }
        };
        for r in &batch.records {
            if let Some(why) = interrupted(r) {
                run.abort(generation, why);
                return;
            }
            match check.step(&sample(r)) {
                SignProgress::Step {
                    step,
                    held_s,
                    elapsed_s,
                } => {
                    if !run.progress(generation, step, held_s, elapsed_s) {
                        return;
                    }
                }
                SignProgress::Done(report) => {
                    if run.finish(generation, report.clone()) {
                        board.record_sign_check(report);
                    }
                    return;
                }
            }
        }
    }
}
