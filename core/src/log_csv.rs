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
/// the barrier flag).
pub const TANDEM_COLUMNS: [&str; 6] = [
    "W(J)",
    "dW_dfm",
    "E(J)",
    "detached",
    "dt(sec)",
    "barrier_violated",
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
    pub fn values(&self) -> [f64; 24] {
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
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let record = record?;
        let row = index
            .iter()
            .zip(wanted)
            .map(|(&i, name)| {
                let cell = record.get(i).unwrap_or("");
                match cell.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(LogReadError::NotANumber {
                        row: k + 1,
                        column: (*name).to_owned(),
                        value: cell.to_owned(),
                    }),
                }
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows.push(row);
    }
    Ok(LogTable { headers, rows })
}

/// Which columns of a log CSV an export gives (`tandem export --columns`,
/// `GET /api/recordings/NAME.csv?columns=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnSet {
    /// The file as it is.
    All,
    /// Exactly [`AUTHORS_COLUMNS`], in order: what the authors' MATLAB
    /// script `plot_Rest_Figures.m` reads (it names 18 variables and fails
    /// on more).
    Authors,
}

impl ColumnSet {
    /// The names a request may give.
    pub const NAMES: &'static str = "`authors` or `all`";

    /// `authors` or `all`.
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "all" => Some(Self::All),
            "authors" => Some(Self::Authors),
            _ => None,
        }
    }
}

/// Longest line (bytes) a projection reads: a log row is under 1 KiB.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// Why a log could not be projected.
#[derive(Debug, Error)]
pub enum ProjectError {
    /// Reading or writing failed.
    #[error(transparent)]
    Io(#[from] io::Error),
    /// The input has no header line.
    #[error("no header line")]
    NoHeader,
    /// A column the projection gives is missing from the header.
    #[error("missing column `{column}`")]
    MissingColumn {
        /// The column's name.
        column: &'static str,
    },
    /// A row has fewer cells than the projection needs, or an unclosed
    /// quote, or is longer than [`MAX_LINE_BYTES`].
    #[error("row {row}: {why}")]
    BadRow {
        /// 1-based data row (the header is row 0).
        row: u64,
        /// What is wrong with it.
        why: &'static str,
    },
}

/// A column projection: built from a log's header line, it maps each row
/// line to the chosen cells, in the chosen order, each cell's text
/// unchanged (no number is parsed or reformatted). Cells are split on
/// commas outside double quotes (RFC 4180), so a trial's text columns
/// after Tandem's may hold quoted commas.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnProjection {
    /// Index in the input of each output column.
    index: Vec<usize>,
    /// The highest input index needed, + 1.
    needed: usize,
}

impl ColumnProjection {
    /// The projection onto [`AUTHORS_COLUMNS`] of a log whose header line
    /// is `header` (names trimmed, so spaces after commas are fine).
    ///
    /// # Errors
    /// [`ProjectError::MissingColumn`] naming the first absent column.
    pub fn authors(header: &str) -> Result<Self, ProjectError> {
        Self::onto(header, &AUTHORS_COLUMNS)
    }

    /// The projection onto `columns` of a log whose header is `header`.
    ///
    /// # Errors
    /// [`ProjectError::MissingColumn`] naming the first absent column.
    pub fn onto(header: &str, columns: &[&'static str]) -> Result<Self, ProjectError> {
        let line = header.trim_end_matches(['\n', '\r']);
        let line = line.strip_prefix('\u{feff}').unwrap_or(line);
        let names: Vec<String> = split_cells(line)
            .ok_or(ProjectError::NoHeader)?
            .into_iter()
            .map(|(a, b)| unquote(line[a..b].trim()))
            .collect();
        let index = columns
            .iter()
            .map(|c| {
                names
                    .iter()
                    .position(|n| n == c)
                    .ok_or(ProjectError::MissingColumn { column: c })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let needed = index.iter().max().map_or(0, |m| m + 1);
        Ok(Self { index, needed })
    }

    /// The output's header line (no newline).
    #[must_use]
    pub fn header(columns: &[&str]) -> String {
        columns.join(",")
    }

    /// Appends the projection of one row `line` (no newline; a trailing
    /// `\r` is dropped) to `out`, without a newline.
    ///
    /// # Errors
    /// [`ProjectError::BadRow`] for a row with too few cells or an unclosed
    /// quote; `row` is the 1-based data row, for the message.
    pub fn project_line(&self, line: &str, row: u64, out: &mut String) -> Result<(), ProjectError> {
        let line = line.trim_end_matches(['\n', '\r']);
        let cells = split_cells(line).ok_or(ProjectError::BadRow {
            row,
            why: "unclosed quote",
        })?;
        if cells.len() < self.needed {
            return Err(ProjectError::BadRow {
                row,
                why: "fewer cells than the header names",
            });
        }
        for (k, &i) in self.index.iter().enumerate() {
            if k > 0 {
                out.push(',');
            }
            let (a, b) = cells[i];
            out.push_str(&line[a..b]);
        }
        Ok(())
    }
}

/// `"text"` → `text` (with `""` → `"`); anything else as it is.
fn unquote(cell: &str) -> String {
    match cell.strip_prefix('"').and_then(|c| c.strip_suffix('"')) {
        Some(inner) => inner.replace("\"\"", "\""),
        None => cell.to_owned(),
    }
}

/// The byte ranges of the cells of one CSV line: split on commas outside
/// double quotes. `None` for an unclosed quote.
fn split_cells(line: &str) -> Option<Vec<(usize, usize)>> {
    let mut cells = Vec::with_capacity(32);
    let mut start = 0;
    let mut quoted = false;
    for (i, b) in line.bytes().enumerate() {
        match b {
            b'"' => quoted = !quoted,
            b',' if !quoted => {
                cells.push((start, i));
                start = i + 1;
            }
            _ => {}
        }
    }
    if quoted {
        return None;
    }
    cells.push((start, line.len()));
    Some(cells)
}

/// Copies the log CSV `input` to `out` as `set` says, line by line (never
/// the whole file in memory: one line buffer, at most [`MAX_LINE_BYTES`]).
/// [`ColumnSet::All`] copies the bytes as they are; [`ColumnSet::Authors`]
/// is [`AuthorsExport`]. Returns the data rows written (0 for `All`, which
/// does not count them).
///
/// # Errors
/// I/O, a header without a wanted column, or a bad row (named).
pub fn export_columns<R: io::BufRead, W: Write>(
    mut input: R,
    set: ColumnSet,
    mut out: W,
) -> Result<u64, ProjectError> {
    match set {
        ColumnSet::All => {
            io::copy(&mut input, &mut out)?;
            out.flush()?;
            Ok(0)
        }
        ColumnSet::Authors => AuthorsExport::new(input)?.write_to(out),
    }
}

/// A log CSV projected onto [`AUTHORS_COLUMNS`]: [`Self::new`] reads and
/// checks the header (so a server can refuse before it answers), then
/// [`Self::write_to`] writes the authors' header and each row's cells of
/// those columns, text unchanged, lines ended by `\n`, one line at a time.
/// Blank lines are skipped; a last line without its newline that does not
/// project (a trial cut while it was written) is dropped.
#[derive(Debug)]
pub struct AuthorsExport<R> {
    input: R,
    projection: ColumnProjection,
}

impl<R: io::BufRead> AuthorsExport<R> {
    /// Reads the header line of `input`.
    ///
    /// # Errors
    /// I/O, no header, or a header without one of the authors' columns.
    pub fn new(mut input: R) -> Result<Self, ProjectError> {
        let mut line = String::with_capacity(1024);
        if read_line_bounded(&mut input, &mut line, 0)? == 0 {
            return Err(ProjectError::NoHeader);
        }
        let projection = ColumnProjection::authors(&line)?;
        Ok(Self { input, projection })
    }

    /// Writes the projection to `out` and flushes it; returns the data rows.
    ///
    /// # Errors
    /// I/O, or a bad row (named).
    pub fn write_to<W: Write>(mut self, mut out: W) -> Result<u64, ProjectError> {
        let mut line = String::with_capacity(1024);
        let mut text = ColumnProjection::header(&AUTHORS_COLUMNS);
        text.push('\n');
        out.write_all(text.as_bytes())?;
        let mut rows = 0u64;
        loop {
            line.clear();
            if read_line_bounded(&mut self.input, &mut line, rows + 1)? == 0 {
                break;
            }
            if line.trim().is_empty() {
                continue;
            }
            text.clear();
            match self.projection.project_line(&line, rows + 1, &mut text) {
                Ok(()) => {}
                Err(_) if !line.ends_with('\n') => break,
                Err(e) => return Err(e),
            }
            rows += 1;
            text.push('\n');
            out.write_all(text.as_bytes())?;
        }
        out.flush()?;
        Ok(rows)
    }
}

/// `read_line` of at most [`MAX_LINE_BYTES`]; a longer line is refused.
fn read_line_bounded<R: io::BufRead>(
    input: &mut R,
    line: &mut String,
    row: u64,
) -> Result<usize, ProjectError> {
    let limit = u64::try_from(MAX_LINE_BYTES).unwrap_or(u64::MAX) + 1;
    let n = io::BufRead::read_line(&mut input.by_ref().take(limit), line)?;
    if n > MAX_LINE_BYTES {
        return Err(ProjectError::BadRow {
            row,
            why: "longer than 1 MiB",
        });
    }
    Ok(n)
}

#[cfg(test)]
#[path = "log_csv_tests.rs"]
mod tests;
