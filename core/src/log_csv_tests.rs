//! Tests of the log CSV writer and reader.

use super::*;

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
