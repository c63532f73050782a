//! Turning a recorded trial into a [`LoadedTrial`]: its log CSV read back
//! as records by tandem-core ([`records_from_log_csv`]), its events (from
//! `NAME.trial.json` or the MCAP's `/events`) as markers. Without events
//! (a CSV alone) the markers come from the records themselves: mode
//! changes, the e-stop, the detachment and parameter-set changes.
//!
//! Pure: the bytes come from the server or (natively) from a file, see
//! [`crate::model::trial_file`].

use tandem_core::control::ControlMode;
use tandem_core::trial::log_records::records_from_log_csv;
use tandem_core::trial::record::TrialRecord;
use tandem_core::trial::recording::TrialEvent;

use crate::model::review::{LoadedTrial, Marker, MarkerKind};
use crate::model::telemetry::TickRecord;

/// The marker of one trial event.
#[must_use]
pub fn marker_of_event(e: &TrialEvent) -> Marker {
    let (kind, label) = match e.kind.as_str() {
        "param" => (
            MarkerKind::Param,
            format!("{}: {} -> {}", e.field, e.from, e.to),
        ),
        "estop" if e.field.is_empty() => (MarkerKind::Estop, format!("e-stop #{}", e.to)),
        "estop" => (MarkerKind::Estop, format!("e-stop #{} ({})", e.to, e.field)),
        "detached" => (MarkerKind::Detach, "detached".to_owned()),
        "mode" => (MarkerKind::Mode, format!("mode: {} -> {}", e.from, e.to)),
        "fault" => (MarkerKind::Other, format!("fault: {}", e.to)),
        other => (MarkerKind::Other, other.to_owned()),
    };
    Marker {
        t: e.t,
        kind,
        label,
    }
}

/// The markers of a trial's events, in time order.
#[must_use]
pub fn markers_of_events(events: &[TrialEvent]) -> Vec<Marker> {
    let mut out: Vec<Marker> = events.iter().map(marker_of_event).collect();
    out.sort_by(|a, b| a.t.total_cmp(&b.t));
    out
}

/// Markers read off the records when the trial's events are not at hand:
/// each change of mode (an e-stop and a detachment as their own kinds),
/// the first detached record, and each change of the parameter set.
#[must_use]
pub fn markers_of_records(records: &[TickRecord]) -> Vec<Marker> {
    let mut out = Vec::new();
    let mut detached = false;
    for pair in records.windows(2) {
        let (before, r) = (&pair[0], &pair[1]);
        if r.control != before.control {
            let kind = match r.control {
                ControlMode::Estopped => MarkerKind::Estop,
                ControlMode::Detached => MarkerKind::Detach,
                _ => MarkerKind::Mode,
            };
            let label = format!(
                "mode: {} -> {}",
                before.control.as_str(),
                r.control.as_str()
            );
            out.push(Marker {
                t: r.t,
                kind,
                label,
            });
        }
        if r.params_seq != before.params_seq {
            out.push(Marker {
                t: r.t,
                kind: MarkerKind::Param,
                label: format!("parameters: set #{}", r.params_seq),
            });
        }
        if r.detached && !detached && r.control != ControlMode::Detached {
            out.push(Marker {
                t: r.t,
                kind: MarkerKind::Detach,
                label: "detached".to_owned(),
            });
        }
        detached |= r.detached;
    }
    out
}

/// A trial from its log CSV (`csv`, the whole file) and, when there is
/// one, its `NAME.trial.json`: the markers are its events, else read off
/// the records.
///
/// # Errors
/// The CSV does not read (the reason names the row and column).
pub fn trial_from_csv(
    name: &str,
    csv: &str,
    record: Option<&TrialRecord>,
) -> Result<LoadedTrial, String> {
    let mut records = records_from_log_csv(csv).map_err(|e| format!("{name}.csv: {e}"))?;
    let markers = match record {
        Some(r) => {
            apply_toggles(&mut records, r);
            markers_of_events(&r.events)
        }
        None => markers_of_records(&records),
    };
    let mut trial = LoadedTrial::new(name, records, markers);
    trial.info = record.cloned();
    Ok(trial)
}

/// Sets each record's BAP, BAP mode and damping mode (not columns of the
/// log) from the trial file: the parameters it started with, then each
/// `param` event of `bap`, `bap_mode` or `damping_mode` from its tick on.
fn apply_toggles(records: &mut [TickRecord], trial: &TrialRecord) {
    let p = &trial.params;
    let (mut bap, mut bap_mode, mut damping) = (p.bap, p.bap_mode, p.damping_mode);
    let mut changes = trial
        .events
        .iter()
        .filter(|e| {
            e.kind == "param" && matches!(e.field.as_str(), "bap" | "bap_mode" | "damping_mode")
        })
        .peekable();
    for r in records {
        while let Some(e) = changes.next_if(|e| e.t <= r.t) {
            match e.field.as_str() {
                "bap" => bap = e.to == "true",
                "bap_mode" => bap_mode = e.to.parse().unwrap_or(bap_mode),
                _ => damping = e.to.parse().unwrap_or(damping),
            }
        }
        r.bap = bap;
        r.bap_mode = bap_mode;
        r.damping_mode = damping;
    }
}

/// Whether `name` is a trial name the server lists (its file stem:
/// letters, digits, `-` and `_`), so it can go into a URL path as is.
#[must_use]
pub fn is_trial_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

#[cfg(test)]
// Exact on purpose: grid times and written values read back bit for bit.
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;

    fn event(t: f64, kind: &str, field: &str, from: &str, to: &str) -> TrialEvent {
        TrialEvent {
            field: field.into(),
            from: from.into(),
            to: to.into(),
            ..TrialEvent::new(0, t, kind)
        }
    }

    #[test]
    fn events_become_markers_with_what_changed() {
        let events = [
            event(2.0, "estop", "dashboard", "", "3"),
            event(0.5, "param", "k1", "0.5", "0.8"),
            event(2.5, "detached", "", "", ""),
            event(1.0, "mode", "", "idle", "running"),
            event(3.0, "fault", "", "", "sensor_stale"),
        ];
        let m = markers_of_events(&events);
        let got: Vec<(f64, MarkerKind, &str)> =
            m.iter().map(|m| (m.t, m.kind, m.label.as_str())).collect();
        assert_eq!(
            got,
            [
                (0.5, MarkerKind::Param, "k1: 0.5 -> 0.8"),
                (1.0, MarkerKind::Mode, "mode: idle -> running"),
                (2.0, MarkerKind::Estop, "e-stop #3 (dashboard)"),
                (2.5, MarkerKind::Detach, "detached"),
                (3.0, MarkerKind::Other, "fault: sensor_stale"),
            ]
        );
    }

    #[test]
    fn records_without_events_give_their_own_markers() {
        let rec = |t: f64, control: ControlMode, params_seq: u64, detached: bool| TickRecord {
            t,
            control,
            params_seq,
            detached,
            ..TickRecord::default()
        };
        let records = [
            rec(0.0, ControlMode::Running, 0, false),
            rec(0.1, ControlMode::Running, 2, false),
            rec(0.2, ControlMode::Running, 2, true),
            rec(0.3, ControlMode::Estopped, 2, true),
        ];
        let m = markers_of_records(&records);
        let got: Vec<(f64, MarkerKind)> = m.iter().map(|m| (m.t, m.kind)).collect();
        assert_eq!(
            got,
            [
                (0.1, MarkerKind::Param),
                (0.2, MarkerKind::Detach),
                (0.3, MarkerKind::Estop),
            ]
        );
    }

    #[test]
    fn bap_bap_mode_and_damping_follow_the_trial_files_events() {
        use tandem_core::params::{BapMode, DampingMode};
        let mut records: Vec<TickRecord> = (0..4)
            .map(|k| TickRecord {
                t: f64::from(k),
                ..TickRecord::default()
            })
            .collect();
        let trial: TrialRecord = serde_json::from_value(serde_json::json!({
            "format": "tandem-trial", "version": 1, "name": "t",
            "labels": {"subject": "", "condition": "", "notes": ""},
            "backend": "sim", "software": {"version": "0", "commit": null},
            "started_utc": "2026-12-16T23:10:27Z", "period_ns": 2_000_000,
            "first_seq": 0, "params": tandem_core::params::Params::default(),
            "params_seq": 0,
            "supervisor": tandem_core::control::SupervisorConfig::default(),
            "initial": tandem_core::control::SupervisorSnapshot::default(),
            "commands": [], "scenario": null, "calibration": null,
            "loop": {"ticks": 4, "skipped_periods": 0, "late_ticks": 0,
                "records_lost": 0, "max_dt_s": 0.002, "long_ticks": 0},
            "metrics": null, "complete": true,
            "events": [event(1.0, "param", "bap", "true", "false"),
                event(2.0, "param", "damping_mode", "variable", "low"),
                event(3.0, "param", "bap_mode", "paper", "predictive")],
        }))
        .expect("a trial file");
        apply_toggles(&mut records, &trial);
        let got: Vec<(bool, DampingMode, BapMode)> = records
            .iter()
            .map(|r| (r.bap, r.damping_mode, r.bap_mode))
            .collect();
        assert_eq!(
            got,
            [
                (true, DampingMode::Variable, BapMode::Paper),
                (false, DampingMode::Variable, BapMode::Paper),
                (false, DampingMode::Low, BapMode::Paper),
                (false, DampingMode::Low, BapMode::Predictive),
            ]
        );
    }

    #[test]
    fn only_file_stems_are_trial_names() {
        assert!(is_trial_name("trial-20261216-231027-001"));
        for bad in ["", "../etc", "a/b", "x.csv", "a b", "a?b"] {
            assert!(!is_trial_name(bad), "{bad}");
        }
    }
}
