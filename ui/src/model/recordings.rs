//! The recordings browser's model and the fetching of a trial: the list
//! from `GET /api/recordings`, and a trial opened as A (review) or B (the
//! overlay) from `GET /api/recordings/NAME.csv` and
//! `GET /api/recordings/NAME` (its `NAME.trial.json`; a trial without one
//! still opens, its markers then read off the records).
//!
//! Opening and leaving review live here too, as methods of [`Dashboard`],
//! so the app, the panels and the entry points (`?trial=`, `--trial`,
//! `--open`) all go through one path.

use tandem_core::protocol::recordings::RecordingList;
use tandem_core::trial_record::TrialRecord;

use crate::api::{ApiFailure, Reply, Request};
use crate::model::review::{LoadedTrial, Review};
use crate::model::trial_load::{is_trial_name, trial_from_csv};
use crate::state::Dashboard;

/// Which side of the review a trial is fetched for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// The trial reviewed (replaces any).
    A,
    /// The trial overlaid on A.
    B,
}

/// A trial being fetched: the CSV and the trial file arrive separately.
#[derive(Debug)]
struct Fetch {
    name: String,
    slot: Slot,
    csv: Option<String>,
    /// `Some(None)`: the trial file is missing or did not parse.
    record: Option<Option<TrialRecord>>,
}

/// What the browser shows and what is being fetched.
#[derive(Debug, Default)]
pub struct RecordingsBrowser {
    /// The last listing, if one came.
    pub list: Option<RecordingList>,
    /// A listing was asked for and has not come back.
    pub listing: bool,
    /// The last failure (listing or opening), in words.
    pub error: Option<String>,
    fetches: Vec<Fetch>,
}

impl RecordingsBrowser {
    /// Names of the trials being fetched now.
    pub fn loading(&self) -> impl Iterator<Item = &str> {
        self.fetches.iter().map(|f| f.name.as_str())
    }
}

impl Dashboard {
    /// Asks for the recordings listing.
    pub fn refresh_recordings(&mut self) {
        self.recordings.listing = true;
        self.outbox.push(Request::ListRecordings);
    }

    /// Fetches the trial `name` from the server, to review (A) or to
    /// overlay (B, once a trial is under review). A name that is not a
    /// trial's file stem is refused here, never put in a URL.
    pub fn fetch_trial(&mut self, name: &str, slot: Slot) {
        if !is_trial_name(name) {
            self.recordings.error = Some(format!("`{name}` is not a trial name"));
            return;
        }
        self.recordings
            .fetches
            .retain(|f| !(f.name == name && f.slot == slot));
        self.recordings.fetches.push(Fetch {
            name: name.to_owned(),
            slot,
            csv: None,
            record: None,
        });
        self.outbox.push(Request::GetRecordingCsv(name.to_owned()));
        self.outbox.push(Request::GetRecording(name.to_owned()));
    }

    /// Shows `trial` (as A, or as B over the one under review; B without an
    /// A is reviewed as A). The plots' window covers the whole of A; live
    /// telemetry goes on into the live history underneath.
    pub fn open_loaded(&mut self, trial: LoadedTrial, slot: Slot) {
        match (&mut self.review, slot) {
            (Some(review), Slot::B) => review.set_b(trial),
            _ => {
                let review = Review::new(trial);
                self.window.live = false;
                self.window.frozen = (review.a.start_s(), review.a.end_s().max(0.001));
                self.review = Some(review);
            }
        }
        self.recordings.error = None;
    }

    /// Leaves review: the live stream again, the plots following it.
    pub fn back_to_live(&mut self) {
        self.review = None;
        self.window.live = true;
    }

    /// Handles the answer to a recordings request.
    pub fn on_recordings_reply(&mut self, request: &Request, outcome: Result<Reply, ApiFailure>) {
        let b = &mut self.recordings;
        match (request, outcome) {
            (Request::ListRecordings, Ok(reply)) => {
                b.listing = false;
                match reply {
                    Reply::Recordings(list) => {
                        b.list = Some(list);
                        b.error = None;
                    }
                    Reply::Unreadable(e) => {
                        b.error = Some(format!("the listing did not parse: {e}"));
                    }
                    _ => {}
                }
            }
            (Request::ListRecordings, Err(e)) => {
                b.listing = false;
                b.error = Some(format!("listing the recordings failed: {e}"));
            }
            (Request::GetRecordingCsv(name), Ok(Reply::Csv(body))) => {
                if let Some(f) = b
                    .fetches
                    .iter_mut()
                    .find(|f| f.name == *name && f.csv.is_none())
                {
                    f.csv = Some(body);
                }
            }
            (Request::GetRecordingCsv(name), Err(e)) => {
                b.fetches.retain(|f| f.name != *name);
                b.error = Some(format!("opening {name} failed: {e}"));
            }
            (Request::GetRecording(name), outcome) => {
                let record = match outcome {
                    Ok(Reply::Recording(record)) => Some(*record),
                    _ => None,
                };
                if let Some(f) = b
                    .fetches
                    .iter_mut()
                    .find(|f| f.name == *name && f.record.is_none())
                {
                    f.record = Some(record);
                }
            }
            _ => {}
        }
        self.finish_fetches();
    }

    /// Opens every fetch whose CSV and trial file have both come.
    fn finish_fetches(&mut self) {
        while let Some(i) = self
            .recordings
            .fetches
            .iter()
            .position(|f| f.csv.is_some() && f.record.is_some())
        {
            let f = self.recordings.fetches.remove(i);
            let csv = f.csv.unwrap_or_default();
            let record = f.record.flatten();
            match trial_from_csv(&f.name, &csv, record.as_ref()) {
                Ok(trial) => self.open_loaded(trial, f.slot),
                Err(e) => self.recordings.error = Some(e),
            }
        }
    }
}

impl crate::App {
    /// Opens the server's recorded trial `name` for review (`?trial=NAME`
    /// in the browser, `--trial NAME` natively); the requests leave with
    /// the next frame.
    pub fn open_trial(&mut self, name: &str) {
        self.state.fetch_trial(name, Slot::A);
    }

    /// Reviews a trial already loaded (`--open FILE`).
    pub fn open_loaded(&mut self, trial: LoadedTrial) {
        self.state.open_loaded(trial, Slot::A);
    }
}
