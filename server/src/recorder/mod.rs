//! Recordings of the live loop: every start … stop is a trial, written by a
//! named recorder thread (never the control thread) fed from the telemetry
//! pump through a bounded channel (a full channel drops and counts), as a
//! log CSV, an MCAP file, an events list and `NAME.trial.json` in the
//! recordings directory ([`session`] keeps the books).

mod calibration_in_force;
pub mod drive_log;
mod files;
mod health;
mod mcap_out;
mod open;
pub mod repair;
mod reserve;
mod session;
mod trial;
mod trial_json;

pub use calibration_in_force::calibration_in_force;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::Duration;

use tandem_core::telemetry::TelemetryRecord;
use tandem_core::trial::record::TimedCommand;

pub use files::{RecordingInfo, is_recording_file, list_recordings, utc_stamp};
pub use health::{OnFailure, RecorderHealth};
pub use open::{open_regular, regular_len};
pub use session::{DEFAULT_MAX_TRIAL_COMMANDS, RecorderSetup, Session};
pub use trial::{FLUSH_EVERY, Trial, TrialError, TrialMeta};
pub use trial_json::{read as read_trial_json, software};

/// Batches the channel holds (a batch is one pump flush, ~2 ms): 8 s.
pub const CHANNEL_BATCHES: usize = 4096;

/// What the recorder thread is told.
#[derive(Debug)]
pub enum RecorderInput {
    /// Consecutive records from the pump.
    Records(Box<[TelemetryRecord]>),
    /// A command the loop applied (before the records of its tick).
    Command(TimedCommand),
    /// The simulated person's scenario was set (the API).
    Scenario(serde_json::Value),
    /// Close the open trial and end.
    Close,
}

/// The sending side, cheap to clone: the pump sends records and the
/// loop's applied commands, the API the scenario. Never blocks.
#[derive(Debug, Clone)]
pub struct RecorderHandle {
    tx: SyncSender<RecorderInput>,
    dropped: Arc<AtomicU64>,
    health: Arc<RecorderHealth>,
}

impl RecorderHandle {
    fn send(&self, input: RecorderInput) {
        if let Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) = self.tx.try_send(input)
        {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Hands a pump flush to the recorder.
    pub fn records(&self, records: &[TelemetryRecord]) {
        if !records.is_empty() {
            self.send(RecorderInput::Records(records.into()));
        }
    }

    /// Tells the recorder the loop applied a command.
    pub fn command(&self, command: TimedCommand) {
        self.send(RecorderInput::Command(command));
    }

    /// Tells the recorder the simulated person's scenario.
    pub fn scenario(&self, scenario: serde_json::Value) {
        self.send(RecorderInput::Scenario(scenario));
    }

    /// Whether the recorder can write.
    #[must_use]
    pub fn health(&self) -> &Arc<RecorderHealth> {
        &self.health
    }

    /// Messages lost because the recorder fell behind.
    #[must_use]
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// Finishes, on a thread of its own, the MCAP of every trial in `dir` a
/// dead server left unfinished, so starting is not held up by a long
/// file; new trials have new names and lock their own files, so they
/// never meet a repair.
fn spawn_repair(dir: PathBuf) -> std::io::Result<()> {
    std::thread::Builder::new()
        .name("tandem-repair".into())
        .spawn(move || match repair::repair_dir(&dir) {
            Err(e) => tracing::warn!("{}: looking for unfinished trials: {e}", dir.display()),
            Ok(outcomes) => {
                for (path, outcome) in outcomes {
                    match outcome {
                        Ok(repair::RepairOutcome::Repaired(r)) => tracing::info!(
                            "{}: an unfinished trial, finished: {} messages ({} from the chunk open at the end), {} trailing bytes dropped",
                            path.display(),
                            r.messages,
                            r.from_open_chunk,
                            r.dropped_bytes
                        ),
                        Ok(_) => {}
                        Err(e) => tracing::warn!("unfinished trial not repaired: {e}"),
                    }
                }
            }
        })
        .map(drop)
}

/// The recorder thread.
#[derive(Debug)]
pub struct Recorder {
    handle: RecorderHandle,
    join: JoinHandle<()>,
    dir: PathBuf,
}

impl Recorder {
    /// Creates the directory if needed and starts the thread.
    ///
    /// # Errors
    /// The directory or the thread could not be created.
    pub fn spawn(
        setup: RecorderSetup,
        sim_starts: Option<rtrb::Consumer<tandem_core::trial::closed_loop::SimStart>>,
    ) -> std::io::Result<Self> {
        std::fs::create_dir_all(&setup.dir)?;
        spawn_repair(setup.dir.clone())?;
        let (tx, rx) = sync_channel(CHANNEL_BATCHES);
        let health = setup.health.clone();
        let handle = RecorderHandle {
            tx,
            dropped: Arc::new(AtomicU64::new(0)),
            health: health.clone(),
        };
        let dir = setup.dir.clone();
        let session = Session::new(setup, sim_starts);
        let join = std::thread::Builder::new()
            .name("tandem-recorder".into())
            .spawn(move || record(&rx, session, &health))?;
        Ok(Self { handle, join, dir })
    }

    /// A sender for the pump and the API.
    #[must_use]
    pub fn handle(&self) -> RecorderHandle {
        self.handle.clone()
    }

    /// The recordings directory.
    #[must_use]
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Closes the open trial (MCAP footer written) and joins the thread.
    pub fn close(self) {
        // Close must get through: wait for room rather than drop it.
        let _ = self.handle.tx.send(RecorderInput::Close);
        let _ = self.join.join();
    }
}

/// A write that failed is a fault of the recorder ([`RecorderHealth`]).
fn report(health: &RecorderHealth, result: Result<(), TrialError>) {
    if let Err(e) = result {
        // With its causes: the MCAP writer's own words hide the OS's
        // ("No space left on device"), which is what the operator needs.
        let mut why = e.to_string();
        let mut cause = std::error::Error::source(&e);
        while let Some(c) = cause {
            let text = c.to_string();
            if !why.contains(&text) {
                why.push_str(": ");
                why.push_str(&text);
            }
            cause = c.source();
        }
        health.fail(&why);
    }
}

/// The recorder's loop: the session cuts the stream into trials and
/// writes them.
fn record(rx: &Receiver<RecorderInput>, mut session: Session, health: &RecorderHealth) {
    loop {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(RecorderInput::Records(batch)) => {
                for r in batch.iter() {
                    report(health, session.record(r));
                }
            }
            Ok(RecorderInput::Command(c)) => session.command(c),
            Ok(RecorderInput::Scenario(s)) => session.scenario(s),
            Ok(RecorderInput::Close) | Err(RecvTimeoutError::Disconnected) => {
                report(health, session.finish());
                return;
            }
            Err(RecvTimeoutError::Timeout) => report(health, session.flush()),
        }
    }
}

#[cfg(test)]
mod tests;
