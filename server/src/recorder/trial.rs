//! The files of one trial: the log CSV (DESIGN §6, the authors' plotting
//! scripts read it), the MCAP file (one JSON channel per signal group,
//! parameters and trial metadata as MCAP metadata) and an events list.
//! Both data files are flushed at least every second so a killed server
//! loses at most the last second: the CSV line by line, the MCAP by ending
//! its chunk (a reader recovers every finished chunk).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::{Duration, Instant};

use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;
use tandem_core::trial::log::{TrialLogWriter, grid_time_s};
use tandem_core::trial::recording::TrialEvent;

use super::files::create_trial_files;
use tandem_core::foxglove::channels::encode_event;

use super::mcap_out::McapOut;

/// How often the files are flushed at least.
pub const FLUSH_EVERY: Duration = Duration::from_secs(1);

/// Why a trial's files failed.
#[derive(Debug, thiserror::Error)]
pub enum TrialError {
    /// File I/O.
    #[error("recording {name}: {source}")]
    Io {
        /// The trial.
        name: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer.
    #[error("recording {name}: {source}")]
    Mcap {
        /// The trial.
        name: String,
        /// The error.
        #[source]
        source: mcap::McapError,
    },
}

/// What a trial is started with.
#[derive(Debug, Clone)]
pub struct TrialMeta {
    /// File stem asked for; [`Trial::create`] takes the next free number
    /// if it is taken ([`super::files::create_trial_files`]).
    pub name: String,
    /// The backend (`sim` or `go1`).
    pub backend: &'static str,
    /// `admittance` (a trial of the controller) or `manual` (a manual
    /// drive), as the MCAP metadata says.
    pub kind: &'static str,
    /// The trial ran in shadow mode (the robot was sent only the stand
    /// command), as the MCAP metadata's `shadow` says.
    pub shadow: bool,
    /// Parameters in force at the start.
    pub params: Params,
    /// Wall-clock start (ns since the Unix epoch): the MCAP log times.
    pub start_unix_ns: u64,
    /// Grid index of the first tick.
    pub first_seq: u64,
    /// The grid period (ns).
    pub period_ns: u64,
}

/// An open trial.
pub struct Trial {
    name: String,
    csv: TrialLogWriter<BufWriter<File>>,
    mcap: McapOut,
    events: BufWriter<File>,
    first_seq: u64,
    period_ns: u64,
    last_t_s: f64,
    last_flush: Instant,
    whole_until_s: f64,
    /// Held while the trial is written: a repair of unfinished files
    /// (`super::repair`) leaves a locked MCAP alone.
    _mcap_lock: Option<nix::fcntl::Flock<File>>,
}

impl std::fmt::Debug for Trial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trial")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl Trial {
    /// Creates `<dir>/<name>.csv`, `.mcap`, `.events.jsonl` and claims
    /// `.trial.json` (returned: the session writes it whole), the trial
    /// starting at the tick `meta.first_seq`. Each file is created new,
    /// never truncated: a stem already taken (another server on the
    /// directory, or this one before a restart in the same second) moves
    /// the trial to the next free number, all files together;
    /// [`Trial::name`] says which.
    ///
    /// # Errors
    /// A file could not be created or written.
    pub fn create(dir: &Path, meta: &TrialMeta) -> Result<(Self, std::path::PathBuf), TrialError> {
        let files = create_trial_files(dir, &meta.name).map_err(|source| TrialError::Io {
            name: meta.name.clone(),
            source,
        })?;
        let name = files.name;
        let io = |source| TrialError::Io {
            name: name.clone(),
            source,
        };
        let mc = |source| TrialError::Mcap {
            name: name.clone(),
            source,
        };
        let csv = TrialLogWriter::new(BufWriter::new(files.csv), meta.first_seq, meta.period_ns)
            .map_err(io)?;
        let events = BufWriter::new(files.events);
        // Before the first byte, so a repair never takes it for a file a
        // dead server left.
        let mcap_lock = super::repair::lock_open_trial(&files.mcap)
            .inspect_err(|e| {
                tracing::warn!(
                    "{name}.mcap: not locked ({e}); a repair run now could take it for unfinished"
                );
            })
            .ok();
        let mcap = McapOut::create(files.mcap, &name, meta).map_err(mc)?;
        Ok((
            Self {
                name,
                csv,
                mcap,
                events,
                first_seq: meta.first_seq,
                period_ns: meta.period_ns,
                last_t_s: 0.0,
                last_flush: Instant::now(),
                whole_until_s: 0.0,
                _mcap_lock: mcap_lock,
            },
            files.trial_json,
        ))
    }

    /// The trial's file stem.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Trial time (s) up to which the files hold every record: the newest
    /// record at the last flush that succeeded.
    #[must_use]
    pub fn whole_until_s(&self) -> f64 {
        self.whole_until_s
    }

    /// Trial time (s) of the newest record written.
    #[must_use]
    pub fn last_t_s(&self) -> f64 {
        self.last_t_s
    }

    fn io(&self) -> impl Fn(std::io::Error) -> TrialError + '_ {
        |source| TrialError::Io {
            name: self.name.clone(),
            source,
        }
    }

    fn mc(&self) -> impl Fn(mcap::McapError) -> TrialError + '_ {
        |source| TrialError::Mcap {
            name: self.name.clone(),
            source,
        }
    }

    /// Appends one record to every file.
    ///
    /// # Errors
    /// A write failed.
    pub fn write(&mut self, r: &TelemetryRecord) -> Result<(), TrialError> {
        let t_s = grid_time_s(r.seq, self.first_seq, self.period_ns);
        self.last_t_s = t_s;
        self.csv.write(r).map_err(self.io())?;
        self.mcap.write_record(r, t_s).map_err(self.mc())?;
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    /// Records an event (MCAP `/events` and the events list).
    ///
    /// # Errors
    /// A write failed.
    pub fn event(&mut self, e: &TrialEvent) -> Result<(), TrialError> {
        let data = encode_event(e);
        self.mcap.write_event(e, &data).map_err(self.mc())?;
        self.events.write_all(&data).map_err(self.io())?;
        self.events.write_all(b"\n").map_err(self.io())
    }

    /// Flushes every file (ending the MCAP chunk).
    ///
    /// # Errors
    /// A write failed.
    pub fn flush(&mut self) -> Result<(), TrialError> {
        self.csv.flush().map_err(self.io())?;
        self.events.flush().map_err(self.io())?;
        self.mcap.flush().map_err(self.mc())?;
        self.last_flush = Instant::now();
        self.whole_until_s = self.last_t_s;
        Ok(())
    }

    /// Closes the trial: the MCAP summary and footer, every file flushed.
    ///
    /// # Errors
    /// A write failed.
    pub fn finish(mut self) -> Result<(), TrialError> {
        self.flush()?;
        self.mcap.finish().map_err(self.mc())?;
        Ok(())
    }
}
