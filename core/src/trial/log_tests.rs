//! The trial CSV's lines: written, read back, and a log from before the
//! measured columns read and written again as it was.

use super::*;
use crate::control::EstopPress;

#[test]
fn grid_times_print_exactly() {
    assert_eq!(grid_time_s(2058 + 7, 7, 2_000_000).to_string(), "4.116");
    // A time summed tick by tick is not the grid time.
    let summed = (0..2058).fold(0.0, |t: f64, _| t + 0.002);
    assert_ne!(summed.to_string(), "4.116", "{summed}");
    for k in 0..100_000u64 {
        let text = grid_time_s(k, 0, 2_000_000).to_string();
        assert!(text.len() <= 8, "{k}: {text}");
    }
}

#[test]
fn a_line_reads_back_as_what_the_tick_saw() {
    let r = TelemetryRecord {
        seq: 1007,
        dt: 0.0023,
        u_h: [1.5, -0.25, 0.125],
        f: [-1.0, -2.0, -3.0, -4.5],
        control: ControlMode::Running,
        fault: Some(Fault::Overrun),
        params_seq: 4,
        sample_fresh: true,
        verdict: Verdict::Rejected(Rejection {
            reason: RejectReason::Jump,
            field: SampleField::F2,
        }),
        skipped: 1,
        sensor_link: LinkStatus::Stale,
        robot_link: LinkStatus::Ok,
        cup_detached: true,
        estop: Some(EstopPress {
            seq: 3,
            source: crate::control::EstopSource::Rest,
        }),
        robot_velocity: [0.25, -0.125, 0.300_000_011_920_928_96],
        sample_age: Some(0.0981),
        state_age: None,
        ..TelemetryRecord::default()
    };
    let mut bytes = Vec::new();
    let mut w = TrialLogWriter::new(&mut bytes, 1000, 2_000_000).expect("header");
    w.write(&r).expect("row");
    drop(w);
    let log = read_trial_log(bytes.as_slice()).expect("read");
    assert_eq!(log.header, trial_header());
    assert!(log.lines[0].starts_with("0.014,"), "{}", log.lines[0]);
    let row = log.rows[0];
    assert_eq!((row.seq, row.params_seq), (1007, 4));
    assert_eq!(row.dt_s, 0.0023);
    assert_eq!((row.u_h, row.f), (r.u_h, r.f));
    assert_eq!(row.mode, ControlMode::Running);
    assert_eq!(row.fault, Some(Fault::Overrun));
    assert!(matches!(row.verdict, Verdict::Rejected(_)));
    assert_eq!(
        (row.skipped, row.sample_fresh, row.cup_detached),
        (1, true, true)
    );
    assert_eq!(row.sensor_link, LinkStatus::Stale);
    assert_eq!(row.robot_velocity, r.robot_velocity);
    assert_eq!((row.sample_age_s, row.state_age_s), (Some(0.0981), None));
    assert!(log.lines[0].ends_with(",0.25,-0.125,0.30000001192092896,0.0981,"));
}

/// A trial logged before the measured columns existed still reads.
#[test]
fn a_log_without_the_measured_columns_reads_them_as_unknown() {
    let mut bytes = Vec::new();
    let mut w = TrialLogWriter::new(&mut bytes, 0, 2_000_000).expect("header");
    w.write(&TelemetryRecord {
        robot_velocity: [1.0; 3],
        sample_age: Some(0.05),
        ..TelemetryRecord::default()
    })
    .expect("row");
    drop(w);
    let text = String::from_utf8(bytes).expect("utf8");
    let cut = |line: &str| {
        let cells: Vec<&str> = line.split(',').collect();
        cells[..cells.len() - MEASURED_COLUMNS.len()].join(",")
    };
    let old: String = text.lines().map(|l| cut(l) + "\n").collect();
    let row = read_trial_log(old.as_bytes()).expect("read").rows[0];
    assert_eq!(row.robot_velocity, [0.0; 3]);
    assert_eq!((row.sample_age_s, row.state_age_s), (None, None));
    let bad = text.replace(",0.05,", ",soon,");
    let e = read_trial_log(bad.as_bytes()).expect_err("bad age");
    assert!(e.to_string().contains("`sample_age(sec)`"), "{e}");
}

#[test]
fn a_bad_cell_names_its_row_and_column() {
    let mut bytes = Vec::new();
    let mut w = TrialLogWriter::new(&mut bytes, 0, 2_000_000).expect("header");
    w.write(&TelemetryRecord::default()).expect("row");
    drop(w);
    let text = String::from_utf8(bytes)
        .expect("utf8")
        .replace(",idle,", ",flying,");
    let e = read_trial_log(text.as_bytes()).expect_err("bad mode");
    assert!(e.to_string().contains("row 1, column `mode`"), "{e}");
}

/// A log from before the measured columns is written again as it was:
/// its header and its cells, so its replay still equals it.
#[test]
fn a_log_without_the_measured_columns_is_written_as_it_was() {
    let records: Vec<TelemetryRecord> = (0..3)
        .map(|k| TelemetryRecord {
            seq: k,
            v: [0.1 * k as f64, 0.0, 0.0],
            sample_age: Some(0.002),
            ..TelemetryRecord::default()
        })
        .collect();
    let mut bytes = Vec::new();
    let mut w = TrialLogWriter::new(&mut bytes, 0, 2_000_000).expect("header");
    for r in &records {
        w.write(r).expect("row");
    }
    drop(w);
    let text = String::from_utf8(bytes).expect("utf8");
    let old: String = text
        .lines()
        .map(|l| without_measured(l).to_owned() + "\n")
        .collect();
    let log = read_trial_log(old.as_bytes()).expect("read");
    assert!(!log.measured);
    assert!(read_trial_log(text.as_bytes()).expect("read").measured);
    let mut again = Vec::new();
    let mut w = TrialLogWriter::like(&mut again, 0, 2_000_000, &log).expect("header");
    for r in &records {
        w.write(r).expect("row");
    }
    drop(w);
    assert_eq!(String::from_utf8(again).expect("utf8"), old);
}
