//! A recorded trial opened from a file, natively (`tandem ui --open
//! FILE.csv|FILE.mcap`): no server needed.
//!
//! - `NAME.csv`: read back by tandem-core; its `NAME.trial.json` beside it,
//!   if there is one, gives the events and labels.
//! - `NAME.mcap`: the recorder's channels (server/src/recorder/channels.rs:
//!   `/control/command`, `/sensor/chambers`, `/barrier`, `/pose`, `/links`,
//!   one JSON message each per record, all at the record's log time) joined
//!   back into records, and `/events` as markers. A file whose recording
//!   was cut off (no summary) opens up to its last whole record.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use tandem_core::control::{ControlMode, LinkStatus};
use tandem_core::recording::TrialEvent;
use tandem_core::trial_record::TrialRecord;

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

#[derive(Deserialize)]
struct Command {
    v: [f64; 3],
    zeta: f64,
    power: f64,
    energy: f64,
    control: ControlMode,
    dt: f64,
}

#[derive(Deserialize)]
struct Chambers {
    f: [f64; 4],
    u_h: [f64; 3],
    fresh: bool,
}

#[derive(Deserialize)]
#[allow(non_snake_case)]
struct Barrier {
    f_m: f64,
    W: f64,
    dW_dfm: f64,
    F_v: f64,
    barrier_violated: bool,
    detached: bool,
}

#[derive(Deserialize)]
struct Pose {
    pose: [f64; 3],
    robot_pose: [f64; 3],
}

#[derive(Deserialize)]
struct Links {
    robot_link: LinkStatus,
    sensor_link: LinkStatus,
}

/// The trial time of a message (every channel's `t`).
#[derive(Deserialize)]
struct Time {
    t: f64,
}

/// The record channels, in [`apply`]'s order: a record is whole when it
/// had one message on each.
const RECORD_TOPICS: [&str; 5] = [
    "/control/command",
    "/sensor/chambers",
    "/barrier",
    "/pose",
    "/links",
];

/// Fills `r` from one message of `topic`; whether it parsed (a later
/// recorder may add fields, never drop these).
fn apply(r: &mut TickRecord, topic: &str, data: &[u8]) -> bool {
    let parse = |r: &mut TickRecord| -> Option<()> {
        match topic {
            "/control/command" => {
                let m: Command = serde_json::from_slice(data).ok()?;
                (r.v, r.zeta, r.power, r.energy, r.control, r.dt) =
                    (m.v, m.zeta, m.power, m.energy, m.control, m.dt);
            }
            "/sensor/chambers" => {
                let m: Chambers = serde_json::from_slice(data).ok()?;
                (r.f, r.u_h, r.sample_fresh) = (m.f, m.u_h, m.fresh);
            }
            "/barrier" => {
                let m: Barrier = serde_json::from_slice(data).ok()?;
                (r.f_m, r.w, r.dw_dfm, r.f_v) = (m.f_m, m.W, m.dW_dfm, m.F_v);
                (r.barrier_violated, r.detached) = (m.barrier_violated, m.detached);
            }
            "/pose" => {
                let m: Pose = serde_json::from_slice(data).ok()?;
                (r.pose, r.robot_pose) = (m.pose, m.robot_pose);
            }
            "/links" => {
                let m: Links = serde_json::from_slice(data).ok()?;
                (r.robot_link, r.sensor_link) = (m.robot_link, m.sensor_link);
            }
            _ => return None,
        }
        r.t = serde_json::from_slice::<Time>(data).ok()?.t;
        Some(())
    };
    parse(r).is_some()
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
        if apply(r, topic, &message.data) {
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
