//! Opening a recorded trial and leaving review, in one place so that the
//! recordings browser, the app and the entry points (`?trial=`, `--trial`,
//! `--open`) all go the same way: the browser's model keeps what is on its
//! way ([`RecordingsBrowser`](crate::model::recordings::RecordingsBrowser)),
//! this asks for the files and shows the trial once they came.

use tandem_core::trial::record::TrialRecord;

use super::Dashboard;
use crate::api::Request;
use crate::model::recordings::Slot;
use crate::model::review::{LoadedTrial, Review};

impl Dashboard {
    /// Asks for the recordings listing.
    pub fn refresh_recordings(&mut self) {
        self.recordings.refresh();
        self.outbox.push(Request::ListRecordings);
    }

    /// Fetches the trial `name` from the server, to review (A) or to
    /// overlay (B, once a trial is under review); a name that is not a
    /// trial's is refused by the browser's model.
    pub fn fetch_trial(&mut self, name: &str, slot: Slot) {
        if self.recordings.fetch(name, slot) {
            self.outbox.push(Request::GetRecordingCsv(name.to_owned()));
            self.outbox.push(Request::GetRecording(name.to_owned()));
        }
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

    /// The log CSV of the trial `name` came.
    pub(super) fn csv_came(&mut self, name: &str, csv: String) {
        self.recordings.csv_came(name, csv);
        self.open_ready();
    }

    /// The trial file of `name` came, or (`None`) is missing or unreadable.
    pub(super) fn record_came(&mut self, name: &str, record: Option<TrialRecord>) {
        self.recordings.record_came(name, record);
        self.open_ready();
    }

    /// Opens every trial whose files have both come.
    fn open_ready(&mut self) {
        while let Some((trial, slot)) = self.recordings.next_ready() {
            match trial {
                Ok(trial) => self.open_loaded(trial, slot),
                Err(e) => self.recordings.error = Some(e),
            }
        }
    }
}
