//! Column projections of a log CSV: the authors' 18 columns of
//! DESIGN §6 out of any log (a live trial's has 34, some of them text),
//! cell text unchanged, one bounded line at a time, for `tandem export`
//! and `GET /api/recordings/NAME.csv?columns=authors`.

use std::io::{self, Read, Write};

use thiserror::Error;

use crate::logs::format::AUTHORS_COLUMNS;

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
