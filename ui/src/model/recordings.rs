//! The recordings browser's model and the fetching of a trial: the list
//! from `GET /api/recordings`, and a trial opened as A (review) or B (the
//! overlay) from `GET /api/recordings/NAME.csv` and
//! `GET /api/recordings/NAME` (its `NAME.trial.json`; a trial without one
//! still opens, its markers then read off the records). The dashboard's
//! state sends the requests and opens a trial once it came; this keeps
//! what is listed and what is on its way.

use tandem_core::protocol::recordings::RecordingList;
use tandem_core::trial::record::TrialRecord;

use crate::model::review::LoadedTrial;
use crate::model::trial_load::{is_trial_name, trial_from_csv};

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

    /// A listing is asked for.
    pub fn refresh(&mut self) {
        self.listing = true;
    }

    /// The listing came.
    pub fn listed(&mut self, list: RecordingList) {
        self.listing = false;
        self.list = Some(list);
        self.error = None;
    }

    /// The listing did not come, or could not be read: `why`, to show.
    pub fn listing_failed(&mut self, why: String) {
        self.listing = false;
        self.error = Some(why);
    }

    /// Starts fetching the trial `name`, to review (A) or to overlay (B,
    /// once a trial is under review); whether to ask for its files. A name
    /// that is not a trial's file stem is refused here (the error shown),
    /// never put in a URL.
    #[must_use]
    pub fn fetch(&mut self, name: &str, slot: Slot) -> bool {
        if !is_trial_name(name) {
            self.error = Some(format!("`{name}` is not a trial name"));
            return false;
        }
        self.fetches.retain(|f| !(f.name == name && f.slot == slot));
        self.fetches.push(Fetch {
            name: name.to_owned(),
            slot,
            csv: None,
            record: None,
        });
        true
    }

    /// The log CSV of the trial `name` came.
    pub fn csv_came(&mut self, name: &str, csv: String) {
        if let Some(f) = self
            .fetches
            .iter_mut()
            .find(|f| f.name == name && f.csv.is_none())
        {
            f.csv = Some(csv);
        }
    }

    /// The log CSV of the trial `name` did not come: the trial is given
    /// up, `why` shown.
    pub fn csv_failed(&mut self, name: &str, why: String) {
        self.fetches.retain(|f| f.name != name);
        self.error = Some(why);
    }

    /// The trial file of `name` came, or (`None`) is missing or unreadable:
    /// the trial opens all the same.
    pub fn record_came(&mut self, name: &str, record: Option<TrialRecord>) {
        if let Some(f) = self
            .fetches
            .iter_mut()
            .find(|f| f.name == name && f.record.is_none())
        {
            f.record = Some(record);
        }
    }

    /// The next trial whose CSV and trial file have both come, read (or
    /// why it could not be), with the side it was fetched for.
    pub fn next_ready(&mut self) -> Option<(Result<LoadedTrial, String>, Slot)> {
        let i = self
            .fetches
            .iter()
            .position(|f| f.csv.is_some() && f.record.is_some())?;
        let f = self.fetches.remove(i);
        let csv = f.csv.unwrap_or_default();
        let record = f.record.flatten();
        Some((trial_from_csv(&f.name, &csv, record.as_ref()), f.slot))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trial_opens_once_both_files_came_and_only_trial_names_are_asked() {
        let mut b = RecordingsBrowser::default();
        assert!(!b.fetch("../etc", Slot::A), "never put in a URL");
        assert_eq!(b.error.as_deref(), Some("`../etc` is not a trial name"));
        assert!(b.fetch("trial-1", Slot::B));
        b.csv_came("trial-1", "not a log".into());
        assert!(b.next_ready().is_none(), "the trial file is still out");
        b.record_came("trial-1", None);
        let (trial, slot) = b.next_ready().expect("both came");
        assert_eq!(slot, Slot::B);
        assert!(trial.is_err_and(|e| e.starts_with("trial-1.csv")));
        assert_eq!(b.loading().count(), 0);
        assert!(b.fetch("trial-2", Slot::A));
        b.csv_failed("trial-2", "opening trial-2 failed".into());
        assert_eq!(b.loading().count(), 0, "given up");
    }
}
