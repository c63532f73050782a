//! The trial-labels form: the server's labels as last read
//! (`GET /api/trial`), the operator's edits, and tandem-core's rules
//! checked as they type (`TrialLabels::validate`, the server's own).

use tandem_core::protocol::trial::TrialLabels;

/// The form's state.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LabelsForm {
    /// What the boxes hold.
    pub edit: TrialLabels,
    /// The server's labels as last heard; `None` until read.
    pub server: Option<TrialLabels>,
    /// The operator changed a box since the last sync: server reads no
    /// longer overwrite the boxes.
    pub dirty: bool,
    /// A PUT is on its way.
    pub pending: bool,
    /// The server's refusal of the last PUT.
    pub server_error: Option<String>,
    /// A label box had the keyboard focus at the last frame (Space types a
    /// space there rather than e-stopping; see `App::logic`).
    pub focused: bool,
}

impl LabelsForm {
    /// The server's labels: shown, and put into the boxes unless the
    /// operator is editing them.
    pub fn sync(&mut self, labels: TrialLabels) {
        if !self.dirty {
            self.edit = labels.clone();
        }
        self.server = Some(labels);
    }

    /// A box changed.
    pub fn edited(&mut self) {
        self.dirty = true;
        self.server_error = None;
    }

    /// What tandem-core says of the boxes (the server's words).
    #[must_use]
    pub fn local_error(&self) -> Option<String> {
        self.edit.validate().err().map(|e| e.to_string())
    }

    /// The labels to PUT, if they pass tandem-core's rules.
    #[must_use]
    pub fn commit(&mut self) -> Option<TrialLabels> {
        if self.local_error().is_some() {
            return None;
        }
        self.pending = true;
        Some(self.edit.clone())
    }

    /// The server stored `labels`.
    pub fn accepted(&mut self, labels: TrialLabels) {
        self.pending = false;
        self.dirty = false;
        self.server_error = None;
        self.sync(labels);
    }

    /// The server refused the PUT: the boxes keep the refused text.
    pub fn refused(&mut self, message: &str) {
        self.pending = false;
        self.server_error = Some(message.to_owned());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_survive_server_reads_until_accepted() {
        let mut f = LabelsForm::default();
        let s1 = TrialLabels {
            subject: "S1".into(),
            ..TrialLabels::default()
        };
        f.sync(s1.clone());
        assert_eq!(f.edit, s1);
        f.edit.subject = "S2".into();
        f.edited();
        f.sync(s1.clone());
        assert_eq!(f.edit.subject, "S2", "the operator's text stays");
        let sent = f.commit().expect("valid");
        assert!(f.pending);
        f.accepted(sent.clone());
        assert_eq!((f.server.as_ref(), f.dirty), (Some(&sent), false));
        f.edit.notes = "\u{7}".into();
        assert!(f.local_error().is_some_and(|e| e.contains("notes")));
        assert_eq!(f.commit(), None, "nothing is sent");
    }
}
