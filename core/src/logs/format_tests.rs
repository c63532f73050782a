//! Tests of the log CSV writer and reader.

use super::*;
use crate::logs::columns::*;

fn row(t: f64) -> LogRow {
    LogRow {
        time_s: t,
        tick: TickOutput {
            v: [0.1, -0.2, 1.0 / 3.0],
            u_h: [5.0, 0.0, -0.25],
            u: [5.0, 0.0, 0.75],
            power_w: 0.123_456_789_012_345_67,
            zeta: 0.4,
            f: [1.0, -2.0, 3.5, -48.0],
            f_m: 1e-7,
            w: 2.0,
            dw_dfm: -3.0,
            f_v: 1.0,
            energy_j: 9.0,
            pose: [1.0, 2.0, -0.5],
            barrier_violated: true,
            f_hat: [0.5, -2.5, 3.25, -47.0],
            f_hat_m: -1.5,
            input_rejected: false,
            dt_s: 0.002,
        },
        detached: true,
    }
}

#[test]
fn header_starts_with_the_authors_columns_exactly() {
    let w = LogWriter::new(Vec::new()).expect("write");
    let text = String::from_utf8(w.into_inner().expect("flush")).expect("utf8");
    let authors = "time(sec),v_x(m/s),v_y(m/s),omega_z(rad/s),f_x(N),f_y(N),tau_z(Nm),p_x(m),p_y(m),theta_z(rad),Power(Watt),d_factor,f_1(N),f_2(N),f_3(N),f_4(N),f_m(N),-f_v";
    assert!(
        text.starts_with(&format!("{authors},W(J),dW_dfm,E(J),detached,")),
        "{text}"
    );
}

#[test]
fn rows_read_back_bit_for_bit() {
    let mut w = LogWriter::new(Vec::new()).expect("write");
    for k in 0..3 {
        w.write_row(&row(f64::from(k) * 0.002)).expect("row");
    }
    let bytes = w.into_inner().expect("flush");
    let all: Vec<&str> = AUTHORS_COLUMNS
        .iter()
        .chain(&TANDEM_COLUMNS)
        .copied()
        .collect();
    let table = read_columns(bytes.as_slice(), &all).expect("read");
    assert_eq!(table.rows.len(), 3);
    for (k, r) in table.rows.iter().enumerate() {
        let expect = row(f64::from(u32::try_from(k).expect("small")) * 0.002).values();
        assert_eq!(
            r.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            expect.map(f64::to_bits).to_vec()
        );
    }
}

#[test]
fn reader_accepts_spaces_and_any_column_order() {
    let text = "b, time(sec) ,a\n1, 0.5, 2\n3,  1.0,4\n";
    let t = read_columns(text.as_bytes(), &["a", "time(sec)"]).expect("read");
    assert_eq!(t.rows, vec![vec![2.0, 0.5], vec![4.0, 1.0]]);
}

#[test]
fn reader_names_missing_column_and_bad_cell() {
    let e = read_columns("a,b\n1,2\n".as_bytes(), &["a", "c"]).unwrap_err();
    assert_eq!(e.to_string(), "missing column `c`");
    let e = read_columns("a,b\n1,2\n3,x\n".as_bytes(), &["a", "b"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "row 2, column `b`: `x` is not a finite number"
    );
    let e = read_columns("a,b\n1,NaN\n".as_bytes(), &["b"]).unwrap_err();
    assert!(matches!(e, LogReadError::NotANumber { row: 1, .. }), "{e}");
    let e = read_columns("a,b\n1,2,3\n".as_bytes(), &["a"]).unwrap_err();
    assert!(matches!(e, LogReadError::Csv(_)), "{e}");
}

/// A sink that keeps what each single `write` call was handed, as a file
/// keeps what each `write(2)` put on disk before a SIGKILL.
#[derive(Debug, Default)]
struct Writes(Vec<Vec<u8>>);

impl Write for Writes {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0.push(buf.to_vec());
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn through_a_bufwriter_every_write_to_the_file_ends_on_a_whole_line() {
    // A small buffer so that many rows overflow it.
    let sink = io::BufWriter::with_capacity(1500, Writes::default());
    let mut w = LogWriter::new(sink).expect("header");
    for k in 0..200 {
        w.write_row(&row(f64::from(k) * 0.002)).expect("row");
    }
    let writes = w
        .into_inner()
        .expect("flush")
        .into_inner()
        .expect("inner")
        .0;
    assert!(
        writes.len() > 10,
        "the buffer overflowed {} times",
        writes.len()
    );
    let mut on_disk = Vec::new();
    for chunk in &writes {
        on_disk.extend_from_slice(chunk);
        // Killed right after this write: the file holds whole lines only.
        assert_eq!(on_disk.last(), Some(&b'\n'), "a write ended mid-line");
    }
    let text = String::from_utf8(on_disk).expect("utf8");
    assert_eq!(text.lines().count(), 201);
}

#[test]
fn grid_times_are_integer_nanoseconds_divided_once() {
    assert_eq!(grid_time_s(2058, 2_000_000).to_string(), "4.116");
    assert_eq!(grid_time_s(9, 2_000_000).to_string(), "0.018");
    assert_eq!(grid_time_s(0, 2_000_000).to_string(), "0");
    assert_eq!(grid_time_s(5000, 2_000_000).to_string(), "10");
    assert_eq!(whole_ns(0.002), Some(2_000_000));
    assert_eq!(whole_ns(-0.079), Some(-79_000_000));
    assert_eq!(whole_ns(1e-10), None);
    assert_eq!(whole_ns(f64::NAN), None);
    assert_eq!(whole_ns(1e300), None);
    // A running sum on the ns grid stays exact; a plain one drifts.
    let (mut exact, mut plain) = (0.0, 0.0);
    for _ in 0..2058 {
        exact = add_time_s(exact, 0.002);
        plain += 0.002;
    }
    assert_eq!(exact.to_string(), "4.116");
    assert_eq!(plain.to_string(), "4.115999999999769");
    assert_eq!(add_time_s(0.5, 1e-10), 0.5 + 1e-10, "off the grid: the sum");
}

/// A live trial's header: the authors' 18, Tandem's 6, then text columns.
fn live_csv() -> String {
    let mut header: Vec<&str> = AUTHORS_COLUMNS.to_vec();
    header.extend(TANDEM_COLUMNS);
    header.extend(["seq", "mode", "fault"]);
    let mut text = header.join(",");
    text.push('\n');
    for k in 0..3 {
        let cells: Vec<String> = (0..24).map(|i| format!("{k}.{i}")).collect();
        text.push_str(&cells.join(","));
        text.push_str(&format!(",{k},running,\"stale, 120 ms\"\n"));
    }
    text
}

#[test]
fn the_authors_projection_keeps_the_first_18_cells_as_text() {
    let input = live_csv();
    let mut out = Vec::new();
    let rows = export_columns(input.as_bytes(), ColumnSet::Authors, &mut out).expect("export");
    assert_eq!(rows, 3);
    let text = String::from_utf8(out).expect("utf8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], AUTHORS_COLUMNS.join(","));
    for (line, orig) in lines[1..].iter().zip(input.lines().skip(1)) {
        let want: Vec<&str> = orig.split(',').take(18).collect();
        assert_eq!(*line, want.join(","));
    }
    assert_eq!(lines.len(), 4);
    // `all` is the file as it is, byte for byte.
    let mut all = Vec::new();
    export_columns(input.as_bytes(), ColumnSet::All, &mut all).expect("copy");
    assert_eq!(all, input.as_bytes());
    assert_eq!(ColumnSet::parse("authors"), Some(ColumnSet::Authors));
    assert_eq!(ColumnSet::parse("all"), Some(ColumnSet::All));
    assert_eq!(ColumnSet::parse("Authors"), None);
}

#[test]
fn the_projection_finds_columns_by_name_and_keeps_cells_unchanged() {
    // Another order, spaces after commas, CRLF, a quoted comma before.
    let mut names: Vec<String> = AUTHORS_COLUMNS
        .iter()
        .rev()
        .map(|c| (*c).to_owned())
        .collect();
    names.insert(3, "\"note, free\"".to_owned());
    let header = names.join(", ");
    let p = ColumnProjection::authors(&format!("{header}\r\n")).expect("all there");
    let mut cells: Vec<String> = (0..18).rev().map(|i| format!(" {i}.50")).collect();
    cells.insert(3, "\"a, \"\"b\"\"\"".to_owned());
    let mut out = String::new();
    p.project_line(&format!("{}\r\n", cells.join(",")), 1, &mut out)
        .expect("row");
    let want: Vec<String> = (0..18).map(|i| format!(" {i}.50")).collect();
    assert_eq!(out, want.join(","));
}

#[test]
fn a_projection_names_the_missing_column_and_the_bad_row() {
    let e = ColumnProjection::authors("time(sec),v_x(m/s)\n").expect_err("short header");
    assert_eq!(e.to_string(), "missing column `v_y(m/s)`");
    let p = ColumnProjection::authors(&AUTHORS_COLUMNS.join(",")).expect("header");
    let mut out = String::new();
    let e = p.project_line("1,2,3", 7, &mut out).expect_err("short row");
    assert_eq!(e.to_string(), "row 7: fewer cells than the header names");
    let e = p
        .project_line(&format!("{},\"open", "0,".repeat(17)), 2, &mut out)
        .expect_err("quote");
    assert_eq!(e.to_string(), "row 2: unclosed quote");
    let input = format!("{}\n1,2\n", AUTHORS_COLUMNS.join(","));
    let e = export_columns(input.as_bytes(), ColumnSet::Authors, Vec::new()).expect_err("row 1");
    assert!(matches!(e, ProjectError::BadRow { row: 1, .. }), "{e}");
    assert!(matches!(
        export_columns(&b""[..], ColumnSet::Authors, Vec::new()),
        Err(ProjectError::NoHeader)
    ));
    // A last line cut while it was written is dropped, not an error.
    let whole = format!(
        "{}\n{}\n",
        AUTHORS_COLUMNS.join(","),
        vec!["5"; 18].join(",")
    );
    let mut out = Vec::new();
    let rows = export_columns(
        format!("{whole}1,2").as_bytes(),
        ColumnSet::Authors,
        &mut out,
    )
    .expect("the cut line dropped");
    assert_eq!((rows, out), (1, whole.into_bytes()));
    // A short row before it, with its newline, is still an error.
    let cut = format!("{}\n0\n1,2", AUTHORS_COLUMNS.join(","));
    assert!(export_columns(cut.as_bytes(), ColumnSet::Authors, Vec::new()).is_err());
}

#[test]
fn log_columns_are_the_design_columns_the_log_has_in_order() {
    let row = LogRow {
        time_s: 0.002,
        tick: TickOutput {
            v: [0.5, -0.25, 0.125],
            energy_j: 1e-300,
            ..TickOutput::default()
        },
        detached: true,
    };
    let mut w = LogWriter::new(Vec::new()).expect("header");
    w.write_row(&row).expect("row");
    w.write_row(&LogRow {
        time_s: 0.004,
        ..row
    })
    .expect("row");
    let bytes = w.into_inner().expect("flush");
    let log = read_log_columns(&bytes).expect("read");
    let all: Vec<&str> = AUTHORS_COLUMNS
        .iter()
        .chain(&TANDEM_COLUMNS)
        .copied()
        .collect();
    assert_eq!(log.names, all);
    assert_eq!(log.columns.len(), 29);
    for (k, column) in log.columns.iter().enumerate() {
        let bits: Vec<u64> = column.iter().map(|x| x.to_bits()).collect();
        let want = [
            row.values()[k].to_bits(),
            if k == 0 {
                0.004f64.to_bits()
            } else {
                row.values()[k].to_bits()
            },
        ];
        assert_eq!(bits, want, "{}", all[k]);
    }
    // The authors' own logs have only their 18; extra columns are left out.
    let authors = format!(
        "{},extra\n{},x\n",
        AUTHORS_COLUMNS.join(", "),
        vec!["1"; 18].join(",")
    );
    let log = read_log_columns(authors.as_bytes()).expect("read");
    assert_eq!(log.names, AUTHORS_COLUMNS);
    assert_eq!(log.columns[17], vec![1.0]);
    let e = read_log_columns(b"time(sec)\n0\n").expect_err("short header");
    assert_eq!(e.to_string(), "missing column `v_x(m/s)`");
}
