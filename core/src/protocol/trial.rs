//! `GET|PUT /api/trial`: the labels of the next trials, and
//! the body `POST /api/control/start` may carry to set them as it starts.
//!
//! A PUT sets the whole object: a key left out becomes `""`. Each value is
//! at most [`MAX_LABEL_CHARS`] characters (Unicode scalar values, not
//! bytes, as JSON Schema's `maxLength` counts them) and printable: no
//! control character (`char::is_control`), except that `notes` may hold
//! line breaks (`\n`, `\r`) and tabs, since notes are free text of several
//! lines. Ordinary spaces and any other Unicode are allowed.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The most characters a label may hold.
pub const MAX_LABEL_CHARS: usize = 200;

/// The labels every trial started from now on carries (until changed).
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TrialLabels {
    /// Who took part (a pseudonym or code, e.g. `S07`); `""` if unset.
    #[schemars(length(max = 200))]
    pub subject: String,
    /// The study condition (e.g. `bap-on`); `""` if unset.
    #[schemars(length(max = 200))]
    pub condition: String,
    /// Free notes; may span lines (`\n`) and hold tabs. `""` if unset.
    #[schemars(length(max = 200))]
    pub notes: String,
}

/// A label that broke its rule (fixed strings, like the other protocol
/// rules, so the 422 body names both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("invalid label `{field}`: {rule}")]
pub struct LabelError {
    /// The JSON key of the offending label.
    pub field: &'static str,
    /// The rule it broke, in words.
    pub rule: &'static str,
}

/// The rule a too long label breaks.
pub const RULE_LENGTH: &str = "must be at most 200 characters";
/// The rule a control character in `subject` or `condition` breaks.
pub const RULE_PRINTABLE: &str = "must be printable: no control characters";
/// The rule a control character in `notes` breaks.
pub const RULE_NOTES_PRINTABLE: &str =
    "must be printable: no control characters other than line breaks and tabs";

fn check(
    field: &'static str,
    value: &str,
    allowed: &[char],
    rule: &'static str,
) -> Result<(), LabelError> {
    if value.chars().count() > MAX_LABEL_CHARS {
        return Err(LabelError {
            field,
            rule: RULE_LENGTH,
        });
    }
    if value
        .chars()
        .any(|c| c.is_control() && !allowed.contains(&c))
    {
        return Err(LabelError { field, rule });
    }
    Ok(())
}

impl TrialLabels {
    /// Checks every label, in the order `subject`, `condition`, `notes`;
    /// the first one broken is named.
    ///
    /// # Errors
    /// The first label that is too long or holds a control character.
    pub fn validate(&self) -> Result<(), LabelError> {
        check("subject", &self.subject, &[], RULE_PRINTABLE)?;
        check("condition", &self.condition, &[], RULE_PRINTABLE)?;
        check(
            "notes",
            &self.notes,
            &['\n', '\r', '\t'],
            RULE_NOTES_PRINTABLE,
        )
    }
}

/// The body of `POST /api/control/start`: none or `{}` keeps the labels;
/// any other object is a whole [`TrialLabels`], set (validated first)
/// before the start is queued.
pub type StartBody = TrialLabels;

/// The reply of `GET /api/trial` and of an accepted `PUT`: the labels
/// stored now.
pub type TrialReply = TrialLabels;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::conformance::check as conforms;
    use crate::protocol::{reply_schema_for, schema_for};
    use serde_json::json;

    fn labels(subject: &str, condition: &str, notes: &str) -> TrialLabels {
        TrialLabels {
            subject: subject.into(),
            condition: condition.into(),
            notes: notes.into(),
        }
    }

    #[test]
    fn lengths_count_characters_not_bytes() {
        let two_byte = "é".repeat(MAX_LABEL_CHARS);
        assert_eq!(labels(&two_byte, "", "").validate(), Ok(()));
        let e = labels(&"a".repeat(201), "", "")
            .validate()
            .expect_err("201");
        assert_eq!((e.field, e.rule), ("subject", RULE_LENGTH));
        let e = labels("", "", &"ü".repeat(201))
            .validate()
            .expect_err("201");
        assert_eq!(e.field, "notes");
        assert_eq!(labels("", "", "").validate(), Ok(()));
    }

    #[test]
    fn control_characters_are_refused_but_notes_may_span_lines() {
        assert_eq!(
            labels("S 07", "bap on", "two\nlines\tand a tab\r\n").validate(),
            Ok(())
        );
        for bad in ["a\nb", "a\tb", "\u{7}", "\u{1b}[31m", "\u{0}", "\u{85}"] {
            let e = labels("", bad, "").validate().expect_err(bad);
            assert_eq!((e.field, e.rule), ("condition", RULE_PRINTABLE), "{bad:?}");
        }
        let e = labels("", "", "bell\u{7}").validate().expect_err("bell");
        assert_eq!((e.field, e.rule), ("notes", RULE_NOTES_PRINTABLE));
        // The first broken label is the one named.
        let e = labels("\u{7}", &"x".repeat(300), "")
            .validate()
            .expect_err("both");
        assert_eq!(e.field, "subject");
    }

    #[test]
    fn absent_keys_are_empty_and_unknown_ones_refused() {
        let parsed: TrialLabels = serde_json::from_value(json!({"subject": "S1"})).expect("parses");
        assert_eq!(parsed, labels("S1", "", ""));
        let e = serde_json::from_value::<TrialLabels>(json!({"subjet": "S1"})).expect_err("typo");
        assert!(e.to_string().contains("unknown field `subjet`"), "{e}");
        serde_json::from_value::<TrialLabels>(json!({"notes": 3})).expect_err("a number");
    }

    #[test]
    fn the_schema_says_what_the_type_reads_and_writes() {
        let request = schema_for::<TrialLabels>();
        conforms(&request, &json!({})).expect("every key optional in a request");
        conforms(&request, &json!({"extra": ""})).expect_err("no such key");
        assert_eq!(
            request["properties"]["notes"]["maxLength"], MAX_LABEL_CHARS,
            "{request:#}"
        );
        let reply = reply_schema_for::<TrialLabels>();
        let written = serde_json::to_value(labels("S1", "c", "")).expect("json");
        conforms(&reply, &written).expect("the reply");
        conforms(&reply, &json!({"subject": ""})).expect_err("a reply writes every key");
    }
}
