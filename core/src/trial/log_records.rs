//! A trial's log CSV read back as the telemetry records it was written
//! from (the dashboard reviews a recorded trial with the same
//! plots and top-down view it draws live, so it needs records, not rows).
//!
//! The authors' 18 columns of DESIGN §6 are required; Tandem's columns and
//! the live trial's ([`crate::trial::log::TRIAL_COLUMNS`]) are read when
//! present, so a `tandem sim` log (29 columns) opens as well as a live
//! trial's (44, with [`crate::trial::log::MEASURED_COLUMNS`]). What a
//! log does not hold comes back as the record's default, except:
//! - `t` is the log's `time(sec)`, the trial's own time from 0;
//! - `robot_pose` is the controller pose (the log has no robot pose);
//! - `control` is `running` when the log has no `mode` column;
//! - `verdict` keeps only its kind (the log does not hold the reason).
//!
//! Pure: the caller reads the file.

use serde::de::DeserializeOwned;

use crate::control::{ControlMode, Fault, LinkStatus};
use crate::logs::format::{AUTHORS_COLUMNS, LogReadError, TANDEM_COLUMNS};
use crate::telemetry::TelemetryRecord;
use crate::trial::log::{MEASURED_COLUMNS, TRIAL_COLUMNS, parse_enum, verdict_of};

/// The column positions of a log's header, by name.
struct Columns {
    /// The authors' 18, all required.
    authors: [usize; 18],
    /// Tandem's 11, each if present.
    tandem: [Option<usize>; 11],
    /// The live trial's 10, each if present.
    trial: [Option<usize>; 10],
    /// What the links measured, each if present.
    measured: [Option<usize>; 5],
}

impl Columns {
    fn of(header: &csv::StringRecord) -> Result<Self, LogReadError> {
        let find = |name: &str| header.iter().position(|h| h == name);
        let mut authors = [0; 18];
        for (slot, name) in authors.iter_mut().zip(AUTHORS_COLUMNS) {
            *slot = find(name).ok_or_else(|| LogReadError::MissingColumn {
                column: name.to_owned(),
            })?;
        }
        Ok(Self {
            authors,
            tandem: TANDEM_COLUMNS.map(find),
            trial: TRIAL_COLUMNS.map(find),
            measured: MEASURED_COLUMNS.map(find),
        })
    }
}

/// One row's cells, with the error naming its row and column.
struct Row<'a> {
    record: &'a csv::StringRecord,
    row: usize,
}

impl Row<'_> {
    fn bad(&self, column: &str, value: &str) -> LogReadError {
        LogReadError::NotANumber {
            row: self.row,
            column: column.to_owned(),
            value: value.to_owned(),
        }
    }

    fn text(&self, i: usize) -> &str {
        self.record.get(i).unwrap_or("")
    }

    fn num(&self, i: usize, column: &str) -> Result<f64, LogReadError> {
        let cell = self.text(i);
        cell.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.bad(column, cell))
    }

    fn flag(&self, i: usize, column: &str) -> Result<bool, LogReadError> {
        Ok(self.num(i, column)? != 0.0)
    }

    fn int(&self, i: usize, column: &str) -> Result<u64, LogReadError> {
        let cell = self.text(i);
        cell.parse::<u64>().map_err(|_| self.bad(column, cell))
    }

    fn named<T: DeserializeOwned>(&self, i: usize, column: &str) -> Result<T, LogReadError> {
        let cell = self.text(i);
        parse_enum(cell).ok_or_else(|| self.bad(column, cell))
    }
}

/// The record of one data row.
fn record_of(row: &Row<'_>, c: &Columns) -> Result<TelemetryRecord, LogReadError> {
    let mut a = [0.0; 18];
    for ((value, &i), name) in a.iter_mut().zip(&c.authors).zip(AUTHORS_COLUMNS) {
        *value = row.num(i, name)?;
    }
    let pose = [a[7], a[8], a[9]];
    let mut r = TelemetryRecord {
        t: a[0],
        v: [a[1], a[2], a[3]],
        u_h: [a[4], a[5], a[6]],
        pose,
        robot_pose: pose,
        power: a[10],
        zeta: a[11],
        f: [a[12], a[13], a[14], a[15]],
        f_m: a[16],
        f_v: a[17],
        control: ControlMode::Running,
        ..TelemetryRecord::default()
    };
    let tandem = |j: usize| c.tandem[j].map(|i| (i, TANDEM_COLUMNS[j]));
    if let Some((i, n)) = tandem(0) {
        r.w = row.num(i, n)?;
    }
    if let Some((i, n)) = tandem(1) {
        r.dw_dfm = row.num(i, n)?;
    }
    if let Some((i, n)) = tandem(2) {
        r.energy = row.num(i, n)?;
    }
    if let Some((i, n)) = tandem(3) {
        r.detached = row.flag(i, n)?;
    }
    if let Some((i, n)) = tandem(4) {
        r.dt = row.num(i, n)?;
    }
    if let Some((i, n)) = tandem(5) {
        r.barrier_violated = row.flag(i, n)?;
    }
    for k in 0..4 {
        if let Some((i, n)) = tandem(6 + k) {
            r.f_hat[k] = row.num(i, n)?;
        }
    }
    if let Some((i, n)) = tandem(10) {
        r.f_hat_m = row.num(i, n)?;
    }
    let trial = |j: usize| c.trial[j].map(|i| (i, TRIAL_COLUMNS[j]));
    if let Some((i, n)) = trial(0) {
        r.seq = row.int(i, n)?;
    }
    if let Some((i, n)) = trial(1) {
        r.control = row.named(i, n)?;
    }
    if let Some((i, n)) = trial(2) {
        r.fault = match row.text(i) {
            "" => None,
            _ => Some(row.named::<Fault>(i, n)?),
        };
    }
    if let Some((i, n)) = trial(3) {
        r.params_seq = row.int(i, n)?;
    }
    if let Some((i, n)) = trial(4) {
        r.sample_fresh = row.flag(i, n)?;
    }
    if let Some((i, n)) = trial(5) {
        r.verdict = verdict_of(row.text(i)).ok_or_else(|| row.bad(n, row.text(i)))?;
    }
    if let Some((i, n)) = trial(6) {
        r.skipped = row.int(i, n)?;
    }
    if let Some((i, n)) = trial(7) {
        r.sensor_link = row.named::<LinkStatus>(i, n)?;
    }
    if let Some((i, n)) = trial(8) {
        r.robot_link = row.named::<LinkStatus>(i, n)?;
    }
    if let Some((i, n)) = trial(9) {
        r.cup_detached = row.flag(i, n)?;
    }
    let measured = |j: usize| c.measured[j].map(|i| (i, MEASURED_COLUMNS[j]));
    for k in 0..3 {
        if let Some((i, n)) = measured(k) {
            r.robot_velocity[k] = row.num(i, n)?;
        }
    }
    let age = |j: usize| match measured(j) {
        Some((i, _)) if row.text(i).is_empty() => Ok(None),
        Some((i, n)) => row.num(i, n).map(Some),
        None => Ok(None),
    };
    r.sample_age = age(3)?;
    r.state_age = age(4)?;
    Ok(r)
}

/// Every row of a log CSV (`text`, the whole file) as a record, in file
/// order. Times must strictly increase.
///
/// # Errors
/// A missing authors' column, a cell that does not parse (row and column
/// named), time that does not increase, or no rows.
pub fn records_from_log_csv(text: &str) -> Result<Vec<TelemetryRecord>, LogReadError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let columns = Columns::of(reader.headers()?)?;
    let mut out: Vec<TelemetryRecord> = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record?;
        let r = record_of(
            &Row {
                record: &record,
                row: k + 1,
            },
            &columns,
        )?;
        if let Some(previous) = out.last().map(|p| p.t).filter(|p| r.t <= *p) {
            return Err(LogReadError::NonIncreasingTime {
                row: k + 1,
                time: r.t,
                previous,
            });
        }
        out.push(r);
    }
    if out.is_empty() {
        return Err(LogReadError::Empty);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::EstopPress;
    use crate::logs::format::{LogRow, LogWriter};
    use crate::trial::log::TrialLogWriter;

    fn live(seq: u64) -> TelemetryRecord {
        let k = seq as f64;
        TelemetryRecord {
            seq,
            t: 99.0 + k,
            dt: 0.002,
            v: [0.1 * k, -0.2, 0.05],
            u_h: [1.5, -0.25 * k, 0.125],
            f: [-1.0, -2.0, -3.0, -4.5 - k],
            f_m: 3.25,
            w: 0.5,
            dw_dfm: -0.125,
            f_v: 0.75,
            zeta: 0.9,
            power: 2.5,
            energy: 0.01 * k,
            pose: [0.3, 0.4 * k, 0.1],
            control: if seq < 12 {
                ControlMode::Running
            } else {
                ControlMode::Estopped
            },
            fault: (seq == 12).then_some(Fault::Overrun),
            params_seq: 4,
            sample_fresh: seq.is_multiple_of(2),
            skipped: u64::from(seq == 11),
            sensor_link: LinkStatus::Stale,
            robot_link: LinkStatus::Ok,
            cup_detached: seq == 12,
            detached: seq == 12,
            robot_velocity: [0.5 * k, 0.0, -0.25],
            sample_age: (seq > 10).then_some(0.004),
            state_age: Some(0.0),
            barrier_violated: seq == 11,
            estop: Some(EstopPress {
                seq: 3,
                source: crate::control::EstopSource::Rest,
            }),
            ..TelemetryRecord::default()
        }
    }

    /// What the trial CSV writer wrote reads back as the records, cell for
    /// cell, on the trial's own time axis.
    #[test]
    fn a_live_trial_reads_back_as_its_records() {
        let written: Vec<TelemetryRecord> = (10..13).map(live).collect();
        let mut bytes = Vec::new();
        let mut w = TrialLogWriter::new(&mut bytes, 10, 2_000_000).expect("header");
        for r in &written {
            w.write(r).expect("row");
        }
        drop(w);
        let text = String::from_utf8(bytes).expect("utf8");
        let read = records_from_log_csv(&text).expect("read");
        assert_eq!(read.len(), 3);
        for (k, (got, want)) in read.iter().zip(&written).enumerate() {
            let expected = TelemetryRecord {
                t: k as f64 * 0.002,
                robot_pose: want.pose,
                // Not in the log.
                estop: None,
                ..*want
            };
            assert_eq!(*got, expected, "row {k}");
        }
    }

    /// A `tandem sim` log (the 29 columns of DESIGN §6) opens too.
    #[test]
    fn an_authors_and_tandem_log_opens_running() {
        let mut bytes = Vec::new();
        let mut w = LogWriter::new(&mut bytes).expect("header");
        for k in 0..2u32 {
            let mut row = LogRow {
                time_s: f64::from(k) * 0.002,
                tick: crate::admittance::TickOutput::default(),
                detached: k == 1,
            };
            row.tick.f_m = 7.0;
            w.write_row(&row).expect("row");
        }
        drop(w);
        let read = records_from_log_csv(std::str::from_utf8(&bytes).expect("utf8")).expect("read");
        assert_eq!(read.len(), 2);
        assert_eq!(read[1].t, 0.002);
        assert!(read[1].detached && !read[0].detached);
        assert_eq!(read[0].f_m, 7.0);
        assert_eq!(read[0].control, ControlMode::Running);
    }

    #[test]
    fn bad_logs_say_why() {
        let header = AUTHORS_COLUMNS.join(",");
        let row = |t: &str| format!("{t}{}", ",0".repeat(17));
        let missing = "time(sec),v_x(m/s)\n0,0\n";
        assert!(matches!(
            records_from_log_csv(missing),
            Err(LogReadError::MissingColumn { column }) if column == "v_y(m/s)"
        ));
        let back = format!("{header}\n{}\n{}\n", row("0.004"), row("0.002"));
        let e = records_from_log_csv(&back).expect_err("time goes back");
        assert!(e.to_string().contains("row 2"), "{e}");
        let nan = format!("{header}\n{}\n", row("x"));
        let e = records_from_log_csv(&nan).expect_err("not a number");
        assert!(e.to_string().contains("column `time(sec)`"), "{e}");
        assert!(matches!(
            records_from_log_csv(&format!("{header}\n")),
            Err(LogReadError::Empty)
        ));
    }
}
