//! The recorder's bookkeeping between the stream and the files: cutting
//! the records into trials, the commands the loop applied (each goes to
//! the trial whose tick it preceded), the supervisor's state before each
//! trial's first tick, the events, the loop statistics and the effort
//! metrics of the trial, and `NAME.trial.json`.
//!
//! The pump hands over commands and records in the loop's order: every
//! command applied before tick k arrives before record k. So the commands
//! pending when a record comes are exactly that tick's.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use tandem_core::admittance::ControllerState;
use tandem_core::control::{SupervisorConfig, SupervisorSnapshot};
use tandem_core::effort::EffortAccumulator;
use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;
use tandem_core::trial::closed_loop::SimStart;
use tandem_core::trial::log::{grid_time_s, trial_log_row};
use tandem_core::trial::record::{
    AppliedCommand, RecordingFailure, TRIAL_FORMAT, TRIAL_VERSION, TimedCommand, TrialKind,
    TrialLoopStats, TrialRecord,
};
use tandem_core::trial::recording::{
    TrialCutter, TrialEvent, TrialStep, param_changes, record_events, request_event,
};

use super::files::utc_stamp;
use super::trial::{Trial, TrialError, TrialMeta};
use super::trial_json::{JSON_EVERY, software, write_atomically};
use crate::preflight_board::PreflightBoard;
use crate::trial_labels::LabelStore;

/// A trial file lists at most this many commands: at ~0.6 kB each about
/// 2.5 MB, rewritten every 2 s. A script changing a parameter 400 times a
/// second grew an unbounded file by 16 MB a minute.
pub const DEFAULT_MAX_TRIAL_COMMANDS: usize = 4096;

/// What the recorder knows from the start.
#[derive(Debug, Clone)]
pub struct RecorderSetup {
    /// The recordings directory.
    pub dir: PathBuf,
    /// `sim` or `go1`.
    pub backend: &'static str,
    /// The parameters the loop starts with.
    pub params: Params,
    /// The loop's grid period (ns).
    pub period_ns: u64,
    /// The supervisor's settings.
    pub supervisor: SupervisorConfig,
    /// The labels in force (the API sets them).
    pub labels: Arc<LabelStore>,
    /// The calibration in force (go1), as JSON.
    pub calibration: Option<serde_json::Value>,
    /// Whether the recorder can write (shared with the API).
    pub health: Arc<super::RecorderHealth>,
    /// Most commands a trial file lists (`[recordings] max_trial_commands`);
    /// events, several a command, at most [`EVENTS_PER_COMMAND`] times that.
    pub max_commands: usize,
    /// The pre-flight's overrides: every trial opens with one
    /// `preflight_override` event per override in force.
    pub preflight: Arc<PreflightBoard>,
}

/// The state as of the last record seen: what a trial that begins with
/// the next record starts from.
#[derive(Debug, Clone, Copy)]
struct Before {
    params: Params,
    params_seq: u64,
    snapshot: SupervisorSnapshot,
    seq: Option<u64>,
}

struct OpenTrial {
    files: Trial,
    json_path: PathBuf,
    record: TrialRecord,
    effort: EffortAccumulator,
    prev: TelemetryRecord,
    json_written: Instant,
}

/// A trial file lists at most this many events per command of its bound
/// (a parameter set changes several fields, one event each).
pub const EVENTS_PER_COMMAND: usize = 4;

/// The recorder thread's state.
pub struct Session {
    setup: RecorderSetup,
    cutter: TrialCutter,
    params: Params,
    params_seq: u64,
    before: Before,
    pending: Vec<TimedCommand>,
    scenario: Option<serde_json::Value>,
    trial: Option<OpenTrial>,
    count: u32,
    sim_starts: Option<rtrb::Consumer<SimStart>>,
    /// Space held back for a failure note.
    reserve: super::reserve::SpaceReserve,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("dir", &self.setup.dir)
            .field("open", &self.trial.as_ref().map(|t| t.record.name.clone()))
            .finish_non_exhaustive()
    }
}

fn unix_ns() -> u64 {
    let d = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

/// RFC 3339 UTC of a Unix time in seconds.
fn rfc3339(unix_s: u64) -> String {
    let s = utc_stamp(unix_s); // YYYYMMDD-HHMMSS
    let b = s.as_bytes();
    if b.len() != 15 {
        return s;
    }
    format!(
        "{}-{}-{}T{}:{}:{}Z",
        &s[0..4],
        &s[4..6],
        &s[6..8],
        &s[9..11],
        &s[11..13],
        &s[13..15]
    )
}

fn snapshot_of(r: &TelemetryRecord) -> SupervisorSnapshot {
    // A record's v is the controller's state v: the tick zeroes a command
    // only where the state is zero already (idle at rest, e-stopped,
    // detached, a scrubbed output).
    SupervisorSnapshot {
        mode: r.control,
        detached: r.detached,
        latest_estop: r.estop,
        controller: ControllerState {
            v: r.v,
            energy_j: r.energy,
            pose: r.pose,
        },
        // The record's u_h is its tick's input: what the next start is
        // judged on.
        held_u_h: r.u_h,
        estimators: r.estimators,
    }
}

impl Session {
    /// A session before the loop's first tick.
    #[must_use]
    pub fn new(setup: RecorderSetup, sim_starts: Option<rtrb::Consumer<SimStart>>) -> Self {
        let params = setup.params;
        Self {
            cutter: TrialCutter::default(),
            params,
            params_seq: 0,
            before: Before {
                params,
                params_seq: 0,
                snapshot: SupervisorSnapshot::default(),
                seq: None,
            },
            pending: Vec::new(),
            scenario: None,
            trial: None,
            count: 0,
            sim_starts,
            reserve: super::reserve::SpaceReserve::of(&setup.dir),
            setup,
        }
    }

    /// The sim world as it was before tick `seq`, if the backend handed
    /// it over (it does at every accepted start), as JSON.
    fn sim_start(&mut self, seq: u64) -> Option<serde_json::Value> {
        let rx = self.sim_starts.as_mut()?;
        let mut found = None;
        while let Ok(s) = rx.pop() {
            if s.seq == seq {
                found = Some(s);
            }
        }
        found.and_then(|s| serde_json::to_value(s).ok())
    }

    /// The directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.setup.dir
    }

    /// The loop applied `c` (before the tick `c.seq`).
    pub fn command(&mut self, c: TimedCommand) {
        if let AppliedCommand::Params { params } = c.command {
            self.params = params;
            self.params_seq = c.cmd_seq;
        }
        self.pending.push(c);
    }

    /// The simulated person's scenario changed (recorded with the next
    /// trials).
    pub fn scenario(&mut self, scenario: serde_json::Value) {
        self.scenario = Some(scenario);
    }

    /// One record of the stream.
    ///
    /// # Errors
    /// A trial's file could not be written (the trial is dropped).
    pub fn record(&mut self, r: &TelemetryRecord) -> Result<(), TrialError> {
        let step = self.cutter.push(r);
        let result = match step {
            TrialStep::Outside => Ok(()),
            TrialStep::Begin => self.begin(r),
            TrialStep::Inside | TrialStep::End => self.continue_trial(r),
        };
        self.pending.clear();
        self.before = Before {
            params: self.params,
            params_seq: self.params_seq,
            snapshot: snapshot_of(r),
            seq: Some(r.seq),
        };
        if step == TrialStep::End {
            self.finish()?;
        }
        if let Err(e) = &result {
            self.abandon(r.seq, e);
        }
        result
    }

    /// A write of the open trial failed: the trial file says why and up
    /// to when the files hold (written into the space held back for it),
    /// and the trial is closed; nothing more is written to it.
    fn abandon(&mut self, seq: u64, e: &TrialError) {
        let Some(t) = self.trial.as_mut() else {
            return;
        };
        let period_s = self.setup.period_ns as f64 * 1e-9;
        // The OS's own words are at the end of the chain (an MCAP error
        // wraps the I/O error that caused it).
        let mut reason = e.to_string();
        let mut source = std::error::Error::source(e);
        while let Some(s) = source {
            let text = s.to_string();
            if !reason.contains(&text) {
                reason = format!("{reason}: {text}");
            }
            source = s.source();
        }
        t.record.recording_failed = Some(RecordingFailure {
            reason,
            failed_at_s: seq.saturating_sub(t.record.first_seq) as f64 * period_s,
            whole_until_s: t.files.whole_until_s(),
        });
        self.reserve.release();
        if let Err(e) = self.write_json(false) {
            tracing::warn!("the failure note could not be written either: {e}");
        }
        self.trial = None;
    }

    fn begin(&mut self, r: &TelemetryRecord) -> Result<(), TrialError> {
        self.count += 1;
        let now = unix_ns();
        let unix_s = now / 1_000_000_000;
        let kind = TrialKind::of(r.control);
        let meta = TrialMeta {
            name: format!("trial-{}-{:03}", utc_stamp(unix_s), self.count),
            kind: kind.as_str(),
            shadow: r.shadow,
            backend: self.setup.backend,
            params: self.before.params,
            start_unix_ns: now,
            first_seq: r.seq,
            period_ns: self.setup.period_ns,
        };
        self.reserve.hold();
        let (files, json_path) = Trial::create(&self.setup.dir, &meta)?;
        tracing::info!(name = files.name(), "recording a trial");
        let record = TrialRecord {
            format: TRIAL_FORMAT.to_owned(),
            version: TRIAL_VERSION,
            name: files.name().to_owned(),
            kind,
            shadow: r.shadow,
            labels: self.setup.labels.get(),
            backend: self.setup.backend.to_owned(),
            software: software(),
            started_utc: rfc3339(unix_s),
            period_ns: self.setup.period_ns,
            first_seq: r.seq,
            params: self.before.params,
            params_seq: self.before.params_seq,
            supervisor: self.setup.supervisor,
            initial: self.before.snapshot,
            commands: Vec::new(),
            events: Vec::new(),
            scenario: self.scenario.clone(),
            // In shadow the simulated robot stood while the rows' commands
            // say where it would have gone: no world of the trial's start
            // runs under them, so its what-if is open loop.
            sim_start: self.sim_start(r.seq).filter(|_| !r.shadow),
            calibration: self.setup.calibration.clone(),
            loop_stats: TrialLoopStats::default(),
            metrics: None,
            complete: false,
            recording_failed: None,
        };
        // A record lost just before the trial leaves its start unknown.
        let lost_before = self
            .before
            .seq
            .map_or(0, |s| r.seq.saturating_sub(s + 1 + r.skipped));
        let mut prev = TelemetryRecord {
            control: self.before.snapshot.mode,
            detached: self.before.snapshot.detached,
            ..*r
        };
        prev.fault = None;
        let mut open = OpenTrial {
            files,
            json_path,
            record,
            effort: EffortAccumulator::new(),
            prev,
            json_written: Instant::now(),
        };
        open.record.loop_stats.records_lost = lost_before;
        let params_before = self.before.params;
        self.trial = Some(open);
        self.write(r, params_before, true)?;
        self.write_json(false)
    }

    fn continue_trial(&mut self, r: &TelemetryRecord) -> Result<(), TrialError> {
        if self.trial.is_none() {
            return Ok(());
        }
        self.write(r, self.before.params, false)?;
        let due = self
            .trial
            .as_ref()
            .is_some_and(|t| t.json_written.elapsed() >= JSON_EVERY);
        if due {
            self.write_json(false)?;
        }
        Ok(())
    }

    /// The tick's commands, events, row and statistics.
    fn write(
        &mut self,
        r: &TelemetryRecord,
        mut params: Params,
        first: bool,
    ) -> Result<(), TrialError> {
        let Some(t) = self.trial.as_mut() else {
            return Ok(());
        };
        let (first_seq, period_ns) = (t.record.first_seq, t.record.period_ns);
        let time = grid_time_s(r.seq, first_seq, period_ns);
        let mut events = Vec::new();
        if first {
            // A check the operator went on without, and why: part of the
            // trial's record from its first tick.
            for o in self.setup.preflight.overrides() {
                let mut e = TrialEvent::new(r.seq, time, "preflight_override");
                e.field = o.check;
                e.to = o.reason;
                events.push(e);
            }
        }
        for c in &self.pending {
            match c.command {
                AppliedCommand::Params { params: next } => {
                    events.extend(param_changes(&params, &next, r.seq, time));
                    params = next;
                }
                AppliedCommand::Request { request } => {
                    events.push(request_event(r.seq, time, request));
                }
            }
            if t.record.commands.len() < self.setup.max_commands {
                t.record.commands.push(*c);
            } else {
                t.record.loop_stats.commands_dropped += 1;
            }
        }
        record_events(&t.prev, r, time, &mut events);
        for e in &events {
            t.files.event(e)?;
        }
        let room =
            (self.setup.max_commands * EVENTS_PER_COMMAND).saturating_sub(t.record.events.len());
        t.record.loop_stats.events_dropped += events.len().saturating_sub(room) as u64;
        t.record.events.extend(events.into_iter().take(room));
        let stats = &mut t.record.loop_stats;
        stats.ticks += 1;
        stats.skipped_periods += r.skipped;
        stats.late_ticks += u64::from(r.skipped > 0);
        if !first {
            stats.records_lost += r.seq.saturating_sub(t.prev.seq + 1 + r.skipped);
        }
        stats.max_dt_s = stats.max_dt_s.max(r.dt);
        // dt is measured; more than a whole ns over the period is late.
        stats.long_ticks += u64::from(r.dt > (period_ns + 1) as f64 * 1e-9);
        t.effort
            .push(&trial_log_row(r, first_seq, period_ns), self.params.f0);
        t.files.write(r)?;
        t.prev = *r;
        Ok(())
    }

    fn write_json(&mut self, complete: bool) -> Result<(), TrialError> {
        let Some(t) = self.trial.as_mut() else {
            return Ok(());
        };
        t.record.metrics = Some(t.effort.finish());
        t.record.complete = complete;
        t.json_written = Instant::now();
        write_atomically(&t.json_path, &t.record).map_err(|source| TrialError::Io {
            name: t.record.name.clone(),
            source,
        })
    }

    /// Flushes the open trial's files (the recorder's idle tick).
    ///
    /// # Errors
    /// A write failed.
    pub fn flush(&mut self) -> Result<(), TrialError> {
        let due = match self.trial.as_mut() {
            Some(t) => {
                if let Err(e) = t.files.flush() {
                    let seq = t.prev.seq;
                    self.abandon(seq, &e);
                    return Err(e);
                }
                t.json_written.elapsed() >= JSON_EVERY
            }
            None => false,
        };
        if due {
            self.write_json(false)?;
        }
        Ok(())
    }

    /// Closes the open trial, if any: its file `complete`, the MCAP footer.
    ///
    /// # Errors
    /// A write failed.
    pub fn finish(&mut self) -> Result<(), TrialError> {
        if self.trial.is_none() {
            return Ok(());
        }
        let json = self.write_json(true);
        if let Some(t) = self.trial.take() {
            tracing::info!(name = t.files.name(), "trial recorded");
            let name = t.files.name().to_owned();
            let ticks = t.prev.seq.saturating_sub(t.record.first_seq) + 1;
            t.files.finish()?;
            // The trial's own byte rate: what the next start's free space
            // is judged on.
            let bytes: u64 = ["csv", "mcap", "events.jsonl", "trial.json"]
                .iter()
                .filter_map(|ext| super::regular_len(&self.setup.dir.join(format!("{name}.{ext}"))))
                .sum();
            let seconds = ticks as f64 * self.setup.period_ns as f64 * 1e-9;
            self.setup.health.measured(bytes, seconds);
        }
        json
    }
}
