//! A recorded trial opened from a file, natively (`tandem ui --open
//! FILE.csv|FILE.mcap`): no server needed.
//!
//! - `NAME.csv`: read back by tandem-core; its `NAME.trial.json` beside it,
//!   if there is one, gives the events and labels.
//! - `NAME.mcap`: the record channels (`tandem_core::foxglove::channels::signals`:
//!   `/control/command`, `/sensor/chambers`, `/barrier`, `/pose`, `/links`,
//!   one JSON message each per record, all at the record's log time) joined
//!   back into records, and `/events` as markers. A file whose recording
//!   was cut off (no summary) opens up to its last whole record.

use std::collections::BTreeMap;
use std::path::Path;

use tandem_core::foxglove::channels::signals::{RECORD_TOPICS, decode_into};
use tandem_core::trial::record::TrialRecord;
use tandem_core::trial::recording::TrialEvent;

use crate::model::review::LoadedTrial;
use crate::model::telemetry::TickRecord;
use crate::model::trial_load::{markers_of_events, markers_of_records, trial_from_csv};

/// Opens a trial's `.csv` or `.mcap` file.
///
/// # Errors
/// The file does not read, has another extension, or does not parse.
pub fn load_file(path: &Path) -> Result<LoadedTrial, String> {
    let shown = path.display();
    let file_name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| format!("{shown}: not a file name"))?;
    if let Some(name) = file_name.strip_suffix(".csv") {
        let csv = std::fs::read_to_string(path).map_err(|e| format!("{shown}: {e}"))?;
        let beside = path.with_file_name(format!("{name}.trial.json"));
        let record = std::fs::read_to_string(beside)
            .ok()
            .and_then(|text| serde_json::from_str::<TrialRecord>(&text).ok());
        trial_from_csv(name, &csv, record.as_ref())
    } else if let Some(name) = file_name.strip_suffix(".mcap") {
        let bytes = std::fs::read(path).map_err(|e| format!("{shown}: {e}"))?;
        trial_from_mcap(name, &bytes)
    } else {
        Err(format!("{shown}: not a trial file (.csv or .mcap)"))
    }
}

/// A trial from the bytes of its MCAP file.
///
/// # Errors
/// Not an MCAP file, or one without a record.
pub fn trial_from_mcap(name: &str, bytes: &[u8]) -> Result<LoadedTrial, String> {
    let stream = mcap::MessageStream::new(bytes).map_err(|e| format!("{name}.mcap: {e}"))?;
    // The five messages of a record share its log time.
    // With a bit per record channel that filled it.
    let mut records: BTreeMap<u64, (TickRecord, u8)> = BTreeMap::new();
    let mut events: Vec<TrialEvent> = Vec::new();
    let mut failure = None;
    for message in stream {
        let message = match message {
            Ok(m) => m,
            Err(e) => {
                failure = Some(e.to_string());
                break;
            }
        };
        if message.channel.topic == "/events" {
            if let Ok(e) = serde_json::from_slice::<TrialEvent>(&message.data) {
                events.push(e);
            }
            continue;
        }
        let topic = message.channel.topic.as_str();
        let Some(bit) = RECORD_TOPICS.iter().position(|t| *t == topic) else {
            continue;
        };
        let (r, filled) = records.entry(message.log_time).or_default();
        if decode_into(r, topic, &message.data) {
            *filled |= 1 << bit;
        }
    }
    // A record cut short (the file ends inside it, or a message did not
    // parse) is left out rather than shown with zeros.
    let records: Vec<TickRecord> = records
        .into_values()
        .filter(|(_, filled)| *filled == 0b1_1111)
        .map(|(r, _)| r)
        .collect();
    if records.is_empty() {
        let why = failure.unwrap_or_else(|| "no records".to_owned());
        return Err(format!("{name}.mcap: {why}"));
    }
    let markers = if events.is_empty() {
        markers_of_records(&records)
    } else {
        markers_of_events(&events)
    };
    Ok(LoadedTrial::new(name, records, markers))
}

#[cfg(test)]
// Exact on purpose: grid times and written values read back bit for bit.
#[allow(clippy::float_cmp)]
#[path = "trial_file_tests.rs"]
mod tests;
