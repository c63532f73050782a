//! The log CSV of DESIGN §6: the authors' 18 columns in order, then Tandem's
//! own. A writer that formats every float in its shortest exact form (so a
//! log reads back bit for bit) and a tolerant reader that finds columns by
//! name, accepts spaces after commas and names the row and column of any bad
//! cell.

use std::io::{self, Read, Write};

use thiserror::Error;

use crate::admittance::TickOutput;

/// The authors' header, exactly, in order (DESIGN §6).
pub const AUTHORS_COLUMNS: [&str; 18] = [
    "time(sec)",
    "v_x(m/s)",
    "v_y(m/s)",
    "omega_z(rad/s)",
    "f_x(N)",
    "f_y(N)",
    "tau_z(Nm)",
    "p_x(m)",
    "p_y(m)",
    "theta_z(rad)",
    "Power(Watt)",
    "d_factor",
    "f_1(N)",
    "f_2(N)",
    "f_3(N)",
    "f_4(N)",
    "f_m(N)",
    "-f_v",
];

/// Tandem's columns after the authors' (DESIGN §6, then the tick's dt and
/// the barrier flag, then the predictive BAP's f̂ and f̂_m,
/// logged in either `bap_mode`).
pub const TANDEM_COLUMNS: [&str; 11] = [
    "W(J)",
    "dW_dfm",
    "E(J)",
    "detached",
    "dt(sec)",
    "barrier_violated",
    "f_hat_1(N)",
    "f_hat_2(N)",
    "f_hat_3(N)",
    "f_hat_4(N)",
    "f_hat_m(N)",
];

/// Nanoseconds in a second.
pub const NS_PER_S: u64 = 1_000_000_000;

/// The time of grid tick `k` of a `period_ns` grid (s): the exact integer
/// count of nanoseconds k · period divided once, so correctly rounded and
/// printed in its shortest form (`4.116`, where `k as f64 * 0.002` or a
/// running sum of 0.002 can read `4.115999999999769`).
#[must_use]
pub fn grid_time_s(k: u64, period_ns: u64) -> f64 {
    ns_to_s(i128::from(k) * i128::from(period_ns))
}

/// `ns` nanoseconds in seconds, with one rounding while |ns| < 2⁵³
/// (104 days).
#[must_use]
pub fn ns_to_s(ns: i128) -> f64 {
    // exact below 2^53 ns; one more rounding beyond
    ns as f64 / 1e9
}

/// `t_s` as a whole number of nanoseconds, if it is one: the `f64`
/// nearest to n / 10⁹ for an integer n (0.002 is 2 000 000 ns; 1e-10 is
/// none). `None` for non-finite times and beyond ±2⁵³ ns.
#[must_use]
pub fn whole_ns(t_s: f64) -> Option<i64> {
    const LIMIT: f64 = 9_007_199_254_740_992.0; // 2^53
    let ns = (t_s * 1e9).round();
    if !(ns.is_finite() && ns.abs() < LIMIT) {
        return None;
    }
    // |ns| < 2^53: exact as an integer
    let n = ns as i64;
    // Exactly the nearest double, bit for bit (so −0 is not 0 ns: the
    // plain sum keeps its sign).
    (ns_to_s(i128::from(n)).to_bits() == t_s.to_bits()).then_some(n)
}

/// `t_s + dt_s`, exactly on the nanosecond grid when both are whole
/// nanoseconds (then correctly rounded: a long run of 2 ms steps reads
/// 4.116, not 4.115999999999769), else the plain sum.
#[must_use]
pub fn add_time_s(t_s: f64, dt_s: f64) -> f64 {
    match (whole_ns(t_s), whole_ns(dt_s)) {
        (Some(t), Some(dt)) => ns_to_s(i128::from(t) + i128::from(dt)),
        _ => t_s + dt_s,
    }
}

/// One log row: a tick's output at its scheduled time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// t_k (s): the tick's scheduled time.
    pub time_s: f64,
    /// The tick's signals.
    pub tick: TickOutput,
    /// The object has left the cup.
    pub detached: bool,
}

impl LogRow {
    /// The row's values in column order (authors' then Tandem's).
    #[must_use]
    pub fn values(&self) -> [f64; 29] {
        let t = &self.tick;
        [
            self.time_s,
            t.v[0],
            t.v[1],
            t.v[2],
            t.u_h[0],
            t.u_h[1],
            t.u_h[2],
            t.pose[0],
            t.pose[1],
            t.pose[2],
            t.power_w,
            t.zeta,
            t.f[0],
            t.f[1],
            t.f[2],
            t.f[3],
            t.f_m,
            t.f_v,
            t.w,
            t.dw_dfm,
            t.energy_j,
            f64::from(u8::from(self.detached)),
            t.dt_s,
            f64::from(u8::from(t.barrier_violated)),
            t.f_hat[0],
            t.f_hat[1],
            t.f_hat[2],
            t.f_hat[3],
            t.f_hat_m,
        ]
    }
}

/// Writes the header, then rows. Floats use Rust's shortest round-trip form.
///
/// Each row is formatted into a reused line buffer and handed to `out` in
/// one `write_all`. A `BufWriter` never splits a write that fits its buffer,
/// so a recording over one ends on a whole line whenever the process is
/// killed between writes: a reader after a crash finds at most the lines
/// still in memory missing, never half a number.
#[derive(Debug)]
pub struct LogWriter<W: Write> {
    out: W,
    /// One row's text; cleared, not freed, between rows.
    line: String,
}

impl<W: Write> LogWriter<W> {
    /// Writes the header line and returns the writer.
    ///
    /// # Errors
    /// Any I/O error of `out`.
    pub fn new(mut out: W) -> io::Result<Self> {
        let header: Vec<&str> = AUTHORS_COLUMNS
            .iter()
            .chain(&TANDEM_COLUMNS)
            .copied()
            .collect();
        writeln!(out, "{}", header.join(","))?;
        Ok(Self {
            out,
            line: String::with_capacity(64 * (AUTHORS_COLUMNS.len() + TANDEM_COLUMNS.len())),
        })
    }

    /// Appends one row, in one write to the underlying writer.
    ///
    /// # Errors
    /// Any I/O error of the underlying writer.
    pub fn write_row(&mut self, row: &LogRow) -> io::Result<()> {
        use std::fmt::Write as _;
        self.line.clear();
        for (i, v) in row.values().iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            // Writing to a String cannot fail.
            let _ = write!(self.line, "{v}");
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }

    /// Flushes and returns the inner writer.
    ///
    /// # Errors
    /// Any I/O error on flush.
    pub fn into_inner(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }

    /// Flushes the inner writer.
    ///
    /// # Errors
    /// Any I/O error on flush.
    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// Why a log could not be read.
#[derive(Debug, Error)]
pub enum LogReadError {
    /// The CSV itself is broken (unbalanced quotes, ragged rows, I/O).
    #[error("malformed CSV: {0}")]
    Csv(#[from] csv::Error),
    /// A required column is missing from the header.
    #[error("missing column `{column}`")]
    MissingColumn {
        /// The column's name.
        column: String,
    },
    /// A cell is not a finite number.
    #[error("row {row}, column `{column}`: `{value}` is not a finite number")]
    NotANumber {
        /// 1-based data row (the header is row 0).
        row: usize,
        /// The column's name.
        column: String,
        /// The cell as written.
        value: String,
    },
    /// Time did not strictly increase.
    #[error("row {row}, column `time(sec)`: time {time} does not increase on {previous}")]
    NonIncreasingTime {
        /// 1-based data row.
        row: usize,
        /// Its time.
        time: f64,
        /// The previous row's time.
        previous: f64,
    },
    /// Fewer rows than needed.
    #[error("no data rows")]
    Empty,
}

/// A whole log read into memory: its header and numeric rows.
#[derive(Debug, Clone, PartialEq)]
pub struct LogTable {
    /// Column names as written, trimmed.
    pub headers: Vec<String>,
    /// Rows of the wanted columns, in the order asked for.
    pub rows: Vec<Vec<f64>>,
}

/// Reads the columns `wanted` (by name; others are ignored) from a CSV log.
/// Every wanted cell of every row must be a finite number.
///
/// # Errors
/// [`LogReadError`] naming the missing column or the bad row and column.
pub fn read_columns<R: Read>(input: R, wanted: &[&str]) -> Result<LogTable, LogReadError> {
    let mut rows = Vec::new();
    let headers = stream_columns(input, wanted, |row| {
        rows.push(row.to_vec());
        true
    })?;
    Ok(LogTable { headers, rows })
}

/// [`read_columns`] one row at a time, holding one row: `row` gets each
/// row's wanted cells, in the order asked for, and returns false to stop
/// reading. The log's header is returned.
///
/// # Errors
/// As [`read_columns`], for the rows read.
pub fn stream_columns<R: Read>(
    input: R,
    wanted: &[&str],
    mut row: impl FnMut(&[f64]) -> bool,
) -> Result<Vec<String>, LogReadError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(input);
    let headers: Vec<String> = reader.headers()?.iter().map(str::to_owned).collect();
    let index: Vec<usize> = wanted
        .iter()
        .map(|w| {
            headers
                .iter()
                .position(|h| h == w)
                .ok_or_else(|| LogReadError::MissingColumn {
                    column: (*w).to_owned(),
                })
        })
        .collect::<Result<_, _>>()?;
    let mut record = csv::StringRecord::new();
    let mut cells = vec![0.0; wanted.len()];
    let mut k = 0;
    while reader.read_record(&mut record)? {
        k += 1;
        for ((&i, name), cell_out) in index.iter().zip(wanted).zip(cells.iter_mut()) {
            let cell = record.get(i).unwrap_or("");
            *cell_out = match cell.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(LogReadError::NotANumber {
                        row: k,
                        column: (*name).to_owned(),
                        value: cell.to_owned(),
                    });
                }
            };
        }
        if !row(&cells) {
            break;
        }
    }
    Ok(headers)
}

/// The DESIGN §6 columns of a log, column by column: what a data frame
/// (Python's `tandem.read_log`) is made of.
#[derive(Debug, Clone, PartialEq)]
pub struct LogColumns {
    /// The columns read, in the log's order: the authors' 18, then each of
    /// Tandem's 11 the header has.
    pub names: Vec<&'static str>,
    /// One vector of values per name, a value per data row.
    pub columns: Vec<Vec<f64>>,
}

/// Reads the DESIGN §6 columns of a log CSV with [`read_columns`] (so with
/// its rules and its errors): the authors' 18, which must be there, then
/// each of Tandem's 11 ([`TANDEM_COLUMNS`]) the header has. A sim or replay
/// log gives all 29; the authors' own logs give 18; a live trial's own
/// columns after them are left out (they are not all numbers).
///
/// # Errors
/// A missing authors' column, or a cell that is not a finite number (row
/// and column named).
pub fn read_log_columns(input: &[u8]) -> Result<LogColumns, LogReadError> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input);
    let header = reader.headers()?;
    let names: Vec<&'static str> = AUTHORS_COLUMNS
        .iter()
        .copied()
        .chain(
            TANDEM_COLUMNS
                .iter()
                .copied()
                .filter(|c| header.iter().any(|h| h == *c)),
        )
        .collect();
    let table = read_columns(input, &names)?;
    let mut columns = vec![Vec::with_capacity(table.rows.len()); names.len()];
    for row in &table.rows {
        for (column, value) in columns.iter_mut().zip(row) {
            column.push(*value);
        }
    }
    Ok(LogColumns { names, columns })
}

#[cfg(test)]
#[path = "format_tests.rs"]
mod tests;
