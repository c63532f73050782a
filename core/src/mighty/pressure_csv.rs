//! Raw MIGHTY pressure recordings as CSV, the input of the calibration fits
//! (DESIGN §4).
//!
//! The reader takes a header naming `p1`…`p5` (p5 = p_v) in any order, as
//! the authors' recorder writes them (`p3,p4,p5,p1,p2`) or otherwise; other
//! columns (a time, say) are ignored. A file without a header whose rows
//! are five numbers is read in the Teensy's wire order `p3,p4,p5,p1,p2`.
//! The writer puts a `time(sec)` column first, then the wire order.
//!
//! ```
//! use tandem_core::mighty::pressure_csv::read_pressures;
//!
//! let csv = "time(sec),p3,p4,p5,p1,p2\n0.0,3,4,5,1,2\n";
//! let samples = read_pressures(csv.as_bytes()).expect("valid");
//! assert_eq!(samples[0].chambers, [1.0, 2.0, 3.0, 4.0]);
//! assert_eq!(samples[0].vacuum, 5.0);
//! ```

use std::io::{Read, Write};

use thiserror::Error;

use crate::mighty::Pressures;

/// Column names in the order the writer (and the wire) uses.
pub const WIRE_COLUMNS: [&str; 5] = ["p3", "p4", "p5", "p1", "p2"];

/// Why a pressure CSV could not be read or written.
#[derive(Debug, Error)]
pub enum PressureCsvError {
    /// The header lacks a pressure column.
    #[error("missing column `{column}` (need p1, p2, p3, p4 and p5 = p_v)")]
    MissingColumn {
        /// The column.
        column: &'static str,
    },
    /// A cell is not a finite number.
    #[error("line {line}, column `{column}`: `{value}` is not a finite number")]
    NotANumber {
        /// 1-based line number in the file.
        line: u64,
        /// The column's name.
        column: String,
        /// The cell.
        value: String,
    },
    /// A row is shorter than the header.
    #[error("line {line}: has {got} fields, the pressure columns need {need}")]
    ShortRow {
        /// 1-based line number.
        line: u64,
        /// Fields found.
        got: usize,
        /// Fields needed.
        need: usize,
    },
    /// The file has no rows.
    #[error("no samples in the file")]
    Empty,
    /// The CSV layer failed (I/O, bad quoting).
    #[error("CSV: {0}")]
    Csv(#[from] csv::Error),
    /// Writing failed.
    #[error("writing: {0}")]
    Io(#[from] std::io::Error),
}

/// Where each pressure lives: column index of p1, p2, p3, p4, p5.
type Layout = [usize; 5];

fn layout_from_header(header: &csv::StringRecord) -> Result<Option<Layout>, PressureCsvError> {
    let is_number = |s: &str| s.parse::<f64>().is_ok();
    if header.len() == 5 && header.iter().all(is_number) {
        return Ok(None);
    }
    let names = ["p1", "p2", "p3", "p4", "p5"];
    let mut layout = [0; 5];
    for (slot, name) in layout.iter_mut().zip(names) {
        *slot = header
            .iter()
            .position(|h| h.trim().eq_ignore_ascii_case(name))
            .ok_or(PressureCsvError::MissingColumn { column: name })?;
    }
    Ok(Some(layout))
}

/// Headerless rows are in wire order p3,p4,p5,p1,p2.
const WIRE_LAYOUT: Layout = [3, 4, 0, 1, 2];

fn parse_row(
    record: &csv::StringRecord,
    layout: &Layout,
    line: u64,
) -> Result<Pressures, PressureCsvError> {
    let need = layout.iter().max().map_or(0, |m| m + 1);
    if record.len() < need {
        return Err(PressureCsvError::ShortRow {
            line,
            got: record.len(),
            need,
        });
    }
    let mut v = [0.0; 5];
    for (k, (dst, &col)) in v.iter_mut().zip(layout).enumerate() {
        let cell = record.get(col).unwrap_or("").trim();
        *dst = cell
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| PressureCsvError::NotANumber {
                line,
                column: format!("p{}", k + 1),
                value: cell.to_owned(),
            })?;
    }
    Ok(Pressures {
        chambers: [v[0], v[1], v[2], v[3]],
        vacuum: v[4],
    })
}

/// Reads every sample of a pressure CSV. Blank lines are skipped.
///
/// # Errors
/// A missing column, a bad cell (naming line and column), or no rows.
pub fn read_pressures<R: Read>(input: R) -> Result<Vec<Pressures>, PressureCsvError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(input);
    let mut records = reader.records();
    let Some(first) = records.next() else {
        return Err(PressureCsvError::Empty);
    };
    let first = first?;
    let mut samples = Vec::new();
    let layout = match layout_from_header(&first)? {
        Some(layout) => layout,
        None => {
            samples.push(parse_row(&first, &WIRE_LAYOUT, 1)?);
            WIRE_LAYOUT
        }
    };
    for record in records {
        let record = record?;
        let line = record.position().map_or(0, csv::Position::line);
        if record.iter().all(str::is_empty) {
            continue;
        }
        samples.push(parse_row(&record, &layout, line)?);
    }
    if samples.is_empty() {
        return Err(PressureCsvError::Empty);
    }
    Ok(samples)
}

/// Writes `time(sec),p3,p4,p5,p1,p2` rows.
#[derive(Debug)]
pub struct PressureCsvWriter<W: Write> {
    out: W,
}

impl<W: Write> PressureCsvWriter<W> {
    /// Writes the header.
    ///
    /// # Errors
    /// The writer's error.
    pub fn new(mut out: W) -> Result<Self, PressureCsvError> {
        writeln!(out, "time(sec),{}", WIRE_COLUMNS.join(","))?;
        Ok(Self { out })
    }

    /// Writes one sample taken `time_s` after the recording began.
    ///
    /// # Errors
    /// The writer's error.
    pub fn write(&mut self, time_s: f64, p: &Pressures) -> Result<(), PressureCsvError> {
        let [p1, p2, p3, p4] = p.chambers;
        writeln!(self.out, "{time_s},{p3},{p4},{},{p1},{p2}", p.vacuum)?;
        Ok(())
    }

    /// The underlying writer, flushed.
    ///
    /// # Errors
    /// The flush error.
    pub fn into_inner(mut self) -> Result<W, PressureCsvError> {
        self.out.flush()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_column_order_and_extra_columns() {
        let csv = "P5, p1 ,note,p2,p3,p4\n300,1,x,2,3,4\n\n301,1.5,y,2,3,4\n";
        let s = read_pressures(csv.as_bytes()).expect("valid");
        assert_eq!(s.len(), 2);
        assert_eq!(s[1].chambers, [1.5, 2.0, 3.0, 4.0]);
        assert_eq!(s[1].vacuum, 301.0);
    }

    #[test]
    fn headerless_rows_are_in_wire_order() {
        let s = read_pressures("3,4,5,1,2\n3,4,6,1,2\n".as_bytes()).expect("valid");
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].chambers, [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s[1].vacuum, 6.0);
    }

    #[test]
    fn writer_output_reads_back() {
        let p = Pressures {
            chambers: [1100.25, 1101.0, 1102.0, 1103.0],
            vacuum: 312.5,
        };
        let mut w = PressureCsvWriter::new(Vec::new()).expect("header");
        w.write(0.1, &p).expect("row");
        let bytes = w.into_inner().expect("flush");
        assert_eq!(read_pressures(&bytes[..]).expect("valid"), vec![p]);
    }

    #[test]
    fn errors_name_line_and_column() {
        let err = read_pressures("p1,p2,p3,p4\n1,2,3,4\n".as_bytes()).expect_err("no p5");
        assert!(err.to_string().contains("`p5`"), "{err}");
        let err = read_pressures("p1,p2,p3,p4,p5\n1,2,3,4,5\n1,2,x,4,5\n".as_bytes())
            .expect_err("bad cell");
        assert!(
            err.to_string().contains("line 3") && err.to_string().contains("p3"),
            "{err}"
        );
        let err = read_pressures("p1,p2,p3,p4,p5\n1,2\n".as_bytes()).expect_err("short");
        assert!(err.to_string().contains("line 2"), "{err}");
        assert!(matches!(
            read_pressures("p1,p2,p3,p4,p5\n".as_bytes()),
            Err(PressureCsvError::Empty)
        ));
    }
}
