//! Recordings of the live loop: every start … stop is a trial, written by a
//! named recorder thread (never the control thread) fed from the telemetry
//! pump through a bounded channel (a full channel drops and counts), as a
//! log CSV, an MCAP file and an events list in the recordings directory.

mod channels;
mod files;
mod trial;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use tandem_core::params::Params;
use tandem_core::recording::{TrialCutter, TrialStep, param_changes};
use tandem_core::telemetry::TelemetryRecord;

pub use files::{RecordingInfo, is_recording_file, list_recordings, utc_stamp};
pub use trial::{FLUSH_EVERY, Trial, TrialError, TrialMeta};

/// Batches the channel holds (a batch is one pump flush, ~2 ms): 8 s.
pub const CHANNEL_BATCHES: usize = 4096;

/// What the recorder thread is told.
#[derive(Debug)]
pub enum RecorderInput {
    /// Consecutive records from the pump.
    Records(Box<[TelemetryRecord]>),
    /// The API changed the parameters (an event of the open trial).
    Params(Params),
    /// Close the open trial and end.
    Close,
}

/// The sending side, cheap to clone: the pump sends records, the API
/// parameter changes. Never blocks.
#[derive(Debug, Clone)]
pub struct RecorderHandle {
    tx: SyncSender<RecorderInput>,
    dropped: Arc<AtomicU64>,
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

    /// Tells the recorder the parameters changed.
    pub fn params_changed(&self, params: Params) {
        self.send(RecorderInput::Params(params));
    }

    /// Messages lost because the recorder fell behind.
    #[must_use]
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// The recorder thread.
#[derive(Debug)]
pub struct Recorder {
    handle: RecorderHandle,
    join: JoinHandle<()>,
    dir: PathBuf,
}

impl Recorder {
    /// Creates `dir` if needed and starts the thread.
    ///
    /// # Errors
    /// The directory or the thread could not be created.
    pub fn spawn(dir: &Path, backend: &'static str, params: Params) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let (tx, rx) = sync_channel(CHANNEL_BATCHES);
        let handle = RecorderHandle {
            tx,
            dropped: Arc::new(AtomicU64::new(0)),
        };
        let worker_dir = dir.to_path_buf();
        let join = std::thread::Builder::new()
            .name("tandem-recorder".into())
            .spawn(move || record(&rx, &worker_dir, backend, params))?;
        Ok(Self {
            handle,
            join,
            dir: dir.to_path_buf(),
        })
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

fn unix_ns() -> u64 {
    let d = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
}

fn report(result: Result<(), TrialError>) {
    if let Err(e) = result {
        tracing::error!("{e}");
    }
}

/// The recorder's loop: cut the stream into trials and write them.
fn record(rx: &Receiver<RecorderInput>, dir: &Path, backend: &'static str, mut params: Params) {
    let mut cutter = TrialCutter::default();
    let mut trial: Option<Trial> = None;
    let mut count = 0u32;
    loop {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(RecorderInput::Records(batch)) => {
                for r in batch.iter() {
                    match cutter.push(r) {
                        TrialStep::Outside => {}
                        TrialStep::Begin => {
                            count += 1;
                            let now = unix_ns();
                            let meta = TrialMeta {
                                name: format!(
                                    "trial-{}-{count:03}",
                                    utc_stamp(now / 1_000_000_000)
                                ),
                                backend,
                                params,
                                start_unix_ns: now,
                            };
                            match Trial::create(dir, &meta, r.t) {
                                Ok(mut t) => {
                                    tracing::info!(name = t.name(), "recording a trial");
                                    report(t.write(r));
                                    trial = Some(t);
                                }
                                Err(e) => tracing::error!("{e}"),
                            }
                        }
                        TrialStep::Inside => {
                            if let Some(t) = trial.as_mut() {
                                report(t.write(r));
                            }
                        }
                        TrialStep::End => {
                            if let Some(mut t) = trial.take() {
                                report(t.write(r));
                                tracing::info!(name = t.name(), "trial recorded");
                                report(t.finish());
                            }
                        }
                    }
                }
            }
            Ok(RecorderInput::Params(next)) => {
                if let Some(t) = trial.as_mut() {
                    for e in param_changes(&params, &next, t.last_t_s()) {
                        report(t.event(&e));
                    }
                }
                params = next;
            }
            Ok(RecorderInput::Close) | Err(RecvTimeoutError::Disconnected) => {
                if let Some(t) = trial.take() {
                    report(t.finish());
                }
                return;
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Some(t) = trial.as_mut() {
                    report(t.flush());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests;
