//! The log CSV of a live trial: the columns of DESIGN §6 (the
//! authors' 18, then Tandem's), then what the supervisor saw and decided
//! at each tick — its grid index, mode, fault, the parameter set, the
//! sample's freshness and verdict, the skipped periods, the links and the
//! backend's detachment signal. With `NAME.trial.json` that is all a tick
//! depends on, so [`crate::trial::replay`] reproduces every cell.
//!
//! `time(sec)` is the exact grid time (seq − first_seq) · period, computed
//! from integer nanoseconds and divided once, so it prints as `4.116`,
//! never `4.115999999999769`.

use std::io::{self, Read, Write};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::control::{ControlMode, Fault, LinkStatus};
use crate::logs::format::{AUTHORS_COLUMNS, LogReadError, LogRow, TANDEM_COLUMNS};
use crate::mighty::plausibility::{RejectReason, Rejection, SampleField, Verdict};
use crate::telemetry::TelemetryRecord;
use crate::trial::recording::log_row;

/// The columns after Tandem's (DESIGN §6 "then any others").
pub const TRIAL_COLUMNS: [&str; 10] = [
    "seq",
    "mode",
    "fault",
    "params_seq",
    "sample_fresh",
    "verdict",
    "skipped",
    "sensor_link",
    "robot_link",
    "cup_detached",
];

/// The last columns: what the links measured at the tick (the robot's
/// reported body velocity, the held sample's and the robot state's ages,
/// docs/hardware.md). The controller does not read them; a replay carries
/// them over from the log, and a log without them (written before they
/// were) still replays, its cells read as 0 and empty.
pub const MEASURED_COLUMNS: [&str; 5] = [
    "robot_v_x(m/s)",
    "robot_v_y(m/s)",
    "robot_omega_z(rad/s)",
    "sample_age(sec)",
    "state_age(sec)",
];

/// Every column of a live trial's CSV, in order.
#[must_use]
pub fn trial_header() -> String {
    AUTHORS_COLUMNS
        .iter()
        .chain(&TANDEM_COLUMNS)
        .chain(&TRIAL_COLUMNS)
        .chain(&MEASURED_COLUMNS)
        .copied()
        .collect::<Vec<_>>()
        .join(",")
}

/// The exact grid time (s) of tick `seq` in a trial that began at
/// `first_seq`: integer nanoseconds divided once (correctly rounded).
#[must_use]
pub fn grid_time_s(seq: u64, first_seq: u64, period_ns: u64) -> f64 {
    crate::logs::format::grid_time_s(seq.saturating_sub(first_seq), period_ns)
}

/// A serde enum's wire name (`running`, `sensor_stale`, `ok`).
fn enum_text<T: Serialize>(value: &T) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// The verdict column: `accepted`, `rejected` or `implausible` (the
/// reason is in the `fault` column and the MCAP; the supervisor acts on
/// the kind alone).
#[must_use]
pub fn verdict_text(v: Verdict) -> &'static str {
    match v {
        Verdict::Accepted => "accepted",
        Verdict::Rejected(_) => "rejected",
        Verdict::Implausible(_) => "implausible",
    }
}

/// The row's log values (DESIGN §6) at its exact grid time.
#[must_use]
pub fn trial_log_row(r: &TelemetryRecord, first_seq: u64, period_ns: u64) -> LogRow {
    LogRow {
        time_s: grid_time_s(r.seq, first_seq, period_ns),
        ..log_row(r, 0.0)
    }
}

/// Writes a live trial's CSV: the header, then one line per record, each
/// in one `write_all` (a crash leaves whole lines, as [`crate::logs::format`]).
#[derive(Debug)]
pub struct TrialLogWriter<W: Write> {
    out: W,
    first_seq: u64,
    period_ns: u64,
    line: String,
    /// Write [`MEASURED_COLUMNS`] (a replay of a log without them does not).
    measured: bool,
}

impl<W: Write> TrialLogWriter<W> {
    /// Writes the header.
    ///
    /// # Errors
    /// Any I/O error of `out`.
    pub fn new(mut out: W, first_seq: u64, period_ns: u64) -> io::Result<Self> {
        writeln!(out, "{}", trial_header())?;
        Ok(Self {
            out,
            first_seq,
            period_ns,
            line: String::with_capacity(1024),
            measured: true,
        })
    }

    /// Writes `log`'s own header, and then its columns: a replay of a log
    /// written before [`MEASURED_COLUMNS`] writes it as it was.
    ///
    /// # Errors
    /// Any I/O error of `out`.
    pub fn like(mut out: W, first_seq: u64, period_ns: u64, log: &TrialLog) -> io::Result<Self> {
        writeln!(out, "{}", log.header)?;
        Ok(Self {
            out,
            first_seq,
            period_ns,
            line: String::with_capacity(1024),
            measured: log.measured,
        })
    }

    /// Appends the record's line.
    ///
    /// # Errors
    /// Any I/O error of `out`.
    pub fn write(&mut self, r: &TelemetryRecord) -> io::Result<()> {
        format_line(&mut self.line, r, self.first_seq, self.period_ns);
        if !self.measured {
            let kept = without_measured(self.line.trim_end()).len();
            self.line.truncate(kept);
            self.line.push('\n');
        }
        self.out.write_all(self.line.as_bytes())
    }

    /// Flushes the inner writer.
    ///
    /// # Errors
    /// Any I/O error on flush.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    /// Flushes and returns the inner writer.
    ///
    /// # Errors
    /// Any I/O error on flush.
    pub fn into_inner(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// The record's CSV line (with its newline) into `line`.
pub fn format_line(line: &mut String, r: &TelemetryRecord, first_seq: u64, period_ns: u64) {
    use std::fmt::Write as _;
    line.clear();
    for (i, v) in trial_log_row(r, first_seq, period_ns)
        .values()
        .iter()
        .enumerate()
    {
        if i > 0 {
            line.push(',');
        }
        // Writing to a String cannot fail.
        let _ = write!(line, "{v}");
    }
    let fault = r.fault.map(|f| enum_text(&f)).unwrap_or_default();
    let _ = writeln!(
        line,
        ",{},{},{},{},{},{},{},{},{},{}",
        r.seq,
        r.control.as_str(),
        fault,
        r.params_seq,
        u8::from(r.sample_fresh),
        verdict_text(r.verdict),
        r.skipped,
        r.sensor_link.as_str(),
        r.robot_link.as_str(),
        u8::from(r.cup_detached),
    );
    // Before the newline: the measured columns (an age not yet known is
    // an empty cell).
    line.pop();
    let [vx, vy, wz] = r.robot_velocity;
    let _ = write!(line, ",{vx},{vy},{wz},");
    if let Some(a) = r.sample_age {
        let _ = write!(line, "{a}");
    }
    line.push(',');
    if let Some(a) = r.state_age {
        let _ = write!(line, "{a}");
    }
    line.push('\n');
}

/// A line (no newline) without its last [`MEASURED_COLUMNS`] cells: what
/// a log written before them has.
#[must_use]
pub fn without_measured(line: &str) -> &str {
    line.rsplitn(MEASURED_COLUMNS.len() + 1, ',')
        .last()
        .unwrap_or(line)
}

/// What a tick saw, read back from a trial's CSV line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialInputRow {
    /// Grid index.
    pub seq: u64,
    /// The command that carried the parameter set in force.
    pub params_seq: u64,
    /// The tick's dt (s).
    pub dt_s: f64,
    /// u_h as the tick used it.
    pub u_h: [f64; 3],
    /// Chamber forces as the tick used them.
    pub f: [f64; 4],
    /// A new sample arrived for the tick.
    pub sample_fresh: bool,
    /// The verdict the tick acted on (the reason is not kept).
    pub verdict: Verdict,
    /// Periods skipped before it.
    pub skipped: u64,
    /// Sensor link.
    pub sensor_link: LinkStatus,
    /// Robot link.
    pub robot_link: LinkStatus,
    /// The backend's detachment signal.
    pub cup_detached: bool,
    /// The mode after the tick, as recorded.
    pub mode: ControlMode,
    /// The tick's fault, as recorded.
    pub fault: Option<Fault>,
    /// The robot's reported body velocity (0 in a log without it).
    pub robot_velocity: [f64; 3],
    /// The held sample's age (s), if the log has it.
    pub sample_age_s: Option<f64>,
    /// The robot state's age (s), if the log has it.
    pub state_age_s: Option<f64>,
}

/// A whole trial CSV: its header line, each data line as written, and
/// what each tick saw.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialLog {
    /// The header line.
    pub header: String,
    /// Each data line as written (no newline).
    pub lines: Vec<String>,
    /// What each tick saw, one per line.
    pub rows: Vec<TrialInputRow>,
    /// The header has [`MEASURED_COLUMNS`] (a log written before them
    /// has not).
    pub measured: bool,
}

pub(crate) fn parse_enum<T: DeserializeOwned>(text: &str) -> Option<T> {
    serde_json::from_value(serde_json::Value::String(text.to_owned())).ok()
}

/// A verdict of that kind (the reason is a placeholder: the supervisor
/// does not read it).
pub(crate) fn verdict_of(text: &str) -> Option<Verdict> {
    let placeholder = Rejection {
        reason: RejectReason::NonFinite,
        field: SampleField::FX,
    };
    match text {
        "accepted" => Some(Verdict::Accepted),
        "rejected" => Some(Verdict::Rejected(placeholder)),
        "implausible" => Some(Verdict::Implausible(placeholder)),
        _ => None,
    }
}

/// Reads a live trial's CSV (the header must be [`trial_header`]'s).
///
/// # Errors
/// A missing column, or a cell that does not parse (row and column named).
pub fn read_trial_log<R: Read>(mut input: R) -> Result<TrialLog, LogReadError> {
    let mut text = String::new();
    input
        .read_to_string(&mut text)
        .map_err(|e| LogReadError::Csv(csv::Error::from(e)))?;
    let mut lines = text.lines();
    let header = lines.next().ok_or(LogReadError::Empty)?.to_owned();
    let header_line = header.clone();
    let names: Vec<&str> = header_line.split(',').map(str::trim).collect();
    let col = |name: &str| {
        names
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| LogReadError::MissingColumn {
                column: name.to_owned(),
            })
    };
    let ix = |names: &[&str]| names.iter().map(|n| col(n)).collect::<Result<Vec<_>, _>>();
    let num = ix(&[
        "dt(sec)",
        "f_x(N)",
        "f_y(N)",
        "tau_z(Nm)",
        "f_1(N)",
        "f_2(N)",
        "f_3(N)",
        "f_4(N)",
    ])?;
    let other = ix(&TRIAL_COLUMNS)?;
    let measured = MEASURED_COLUMNS.map(|n| names.iter().position(|h| *h == n));
    let mut out = TrialLog {
        header,
        lines: Vec::new(),
        rows: Vec::new(),
        measured: measured.iter().all(Option::is_some),
    };
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let bad = |column: &str, value: &str| LogReadError::NotANumber {
            row: k + 1,
            column: column.to_owned(),
            value: value.to_owned(),
        };
        let cell = |i: usize| cells.get(i).copied().unwrap_or("");
        let mut x = [0.0; 8];
        for (j, &i) in num.iter().enumerate() {
            x[j] = cell(i)
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(names[i], cell(i)))?;
        }
        let text = |j: usize| cell(other[j]);
        let int = |j: usize| {
            text(j)
                .parse::<u64>()
                .map_err(|_| bad(TRIAL_COLUMNS[j], text(j)))
        };
        let flag = |j: usize| match text(j) {
            "0" => Ok(false),
            "1" => Ok(true),
            v => Err(bad(TRIAL_COLUMNS[j], v)),
        };
        let named = |j: usize| {
            parse_enum::<LinkStatus>(text(j)).ok_or_else(|| bad(TRIAL_COLUMNS[j], text(j)))
        };
        // A measured cell: absent column or empty cell → None.
        let measure = |j: usize| match measured[j].map(cell) {
            None | Some("") => Ok(None),
            Some(v) => v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| bad(MEASURED_COLUMNS[j], v)),
        };
        let fault = match text(2) {
            "" => None,
            v => Some(parse_enum::<Fault>(v).ok_or_else(|| bad("fault", v))?),
        };
        out.rows.push(TrialInputRow {
            seq: int(0)?,
            params_seq: int(3)?,
            mode: parse_enum::<ControlMode>(text(1)).ok_or_else(|| bad("mode", text(1)))?,
            fault,
            sample_fresh: flag(4)?,
            verdict: verdict_of(text(5)).ok_or_else(|| bad("verdict", text(5)))?,
            skipped: int(6)?,
            sensor_link: named(7)?,
            robot_link: named(8)?,
            cup_detached: flag(9)?,
            dt_s: x[0],
            u_h: [x[1], x[2], x[3]],
            f: [x[4], x[5], x[6], x[7]],
            robot_velocity: [
                measure(0)?.unwrap_or(0.0),
                measure(1)?.unwrap_or(0.0),
                measure(2)?.unwrap_or(0.0),
            ],
            sample_age_s: measure(3)?,
            state_age_s: measure(4)?,
        });
        out.lines.push(line.to_owned());
    }
    if out.rows.is_empty() {
        return Err(LogReadError::Empty);
    }
    Ok(out)
}

#[cfg(test)]
#[path = "log_tests.rs"]
mod tests;
