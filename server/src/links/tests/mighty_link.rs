//! `MightyLink` reading real pseudo-terminals: the stand-in cup, and a bare
//! pty for byte-exact framing cases.

use std::time::{Duration, Instant};

use tandem_core::mighty::{Calibration, Pressures, format_line};
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};
use tandem_standins::pty::Pty;
use tandem_standins::simulated_cup::CupInput;

use super::super::mighty_serial::{MightyLink, SerialConfig};
use super::wait_until;

fn open(path: &std::path::Path) -> MightyLink {
    MightyLink::open(&SerialConfig {
        port: Some(path.to_owned()),
        read_timeout: Duration::from_millis(10),
        ..SerialConfig::default()
    })
    .expect("open pty slave")
}

fn line(chambers: [f64; 4], vacuum: f64) -> String {
    format_line(&Pressures { chambers, vacuum })
}

fn write(pty: &mut Pty, text: &str) {
    assert!(pty.write_all_or_drop(text.as_bytes()).expect("write"));
}

fn wait_for_seq(link: &MightyLink, seq: u64) {
    let samples = link.samples();
    wait_until(Duration::from_secs(2), || {
        samples.latest().is_some_and(|s| s.seq >= seq)
    });
}

#[test]
fn the_stand_in_cup_streams_calibrated_samples() {
    let cup = FakeMighty::start(FakeMightyConfig {
        rate_hz: 100.0,
        initial: CupInput {
            pull_n: 20.0,
            turn_nm: 0.1,
            ..CupInput::default()
        },
        ..FakeMightyConfig::default()
    })
    .expect("fake cup");
    let link = open(cup.slave_path());
    wait_for_seq(&link, 5);
    let s = link.samples().latest().expect("sample");
    // Two decimals on the wire: ≤ 0.005 · c per chamber.
    assert!((s.u_h[0] - 20.0).abs() < 0.01, "{:?}", s.u_h);
    assert!(s.u_h[1].abs() < 1e-9);
    assert!((s.u_h[2] - 0.1).abs() < 0.001, "{:?}", s.u_h);
    assert!(!s.vacuum_lost);
    assert!(s.age(Instant::now()) < Duration::from_millis(500));
    // Vacuum loss shows in the next samples.
    cup.apply(&CupCommand::VacuumLost(true));
    let samples = link.samples();
    wait_until(Duration::from_secs(2), || {
        samples.latest().is_some_and(|s| s.vacuum_lost)
    });
    let health = link.health();
    assert!(health.connected);
    assert_eq!(health.malformed + health.overlong, 0);
}

#[test]
fn a_stalled_stream_leaves_the_last_sample_ageing() {
    let cup = FakeMighty::start(FakeMightyConfig {
        rate_hz: 100.0,
        ..FakeMightyConfig::default()
    })
    .expect("fake cup");
    let link = open(cup.slave_path());
    wait_for_seq(&link, 3);
    cup.apply(&CupCommand::Stall(true));
    std::thread::sleep(Duration::from_millis(50));
    let held = link.samples().latest().expect("sample");
    std::thread::sleep(Duration::from_millis(300));
    let later = link.samples().latest().expect("sample");
    assert_eq!(later.seq, held.seq, "nothing new while stalled");
    assert!(later.age(Instant::now()) >= Duration::from_millis(300));
    cup.apply(&CupCommand::Stall(false));
    wait_for_seq(&link, held.seq + 1);
}

#[test]
fn malformed_and_overlong_lines_are_counted_and_dropped() {
    let mut pty = Pty::open_raw().expect("pty");
    let link = open(pty.slave_path());
    let cal = Calibration::default();
    let good = line(cal.b, 0.0);
    // A leading terminator syncs the framer; then one good line.
    write(&mut pty, &format!("\n{good}"));
    wait_for_seq(&link, 1);
    let first = link.samples().latest().expect("sample");
    for bad in [
        "1,2,3\r\n",
        "a,b,c,d,e\r\n",
        "1,2,3,4,5,6\r\n",
        "1,2,,4,5\n",
        "1,2,3,4,inf\n",
        "\u{fffd}\u{fffd},2,3,4,5\n",
    ] {
        write(&mut pty, bad);
    }
    write(&mut pty, &format!("{}\n", "9".repeat(500)));
    let marker = line([1.0, 2.0, 3.0, 4.0], 5.0);
    write(&mut pty, &marker);
    wait_for_seq(&link, 2);
    let s = link.samples().latest().expect("sample");
    assert_eq!(s.pressures.chambers, [1.0, 2.0, 3.0, 4.0]);
    assert_eq!(s.pressures.vacuum, 5.0);
    assert_eq!(first.seq, 1);
    let health = link.health();
    assert_eq!(health.malformed, 6, "{health:?}");
    assert_eq!(health.overlong, 1, "{health:?}");
    assert_eq!(health.lines_ok, 2);
}

#[test]
fn a_line_split_across_writes_is_used_only_when_whole() {
    let mut pty = Pty::open_raw().expect("pty");
    let link = open(pty.slave_path());
    write(&mut pty, "\r\n");
    let text = line([1100.0, 1101.0, 1102.0, 1103.0], 300.0);
    let (head, tail) = text.split_at(text.len() / 2);
    write(&mut pty, head);
    std::thread::sleep(Duration::from_millis(100));
    assert_eq!(link.samples().latest(), None, "half a line is not a sample");
    write(&mut pty, tail);
    wait_for_seq(&link, 1);
    let s = link.samples().latest().expect("sample");
    assert_eq!(s.pressures.chambers, [1100.0, 1101.0, 1102.0, 1103.0]);
    assert_eq!(link.health().malformed, 0);
}

#[test]
fn lf_crlf_and_cr_endings_all_work_and_the_first_fragment_is_dropped() {
    let mut pty = Pty::open_raw().expect("pty");
    let link = open(pty.slave_path());
    // The reader may have opened mid-line: what precedes the first
    // terminator is dropped even if it parses.
    write(&mut pty, "1,2,3,4,5\r\n");
    write(&mut pty, "1,2,3,4,6\n");
    write(&mut pty, "1,2,3,4,7\r");
    write(&mut pty, "1,2,3,4,8\r\n");
    wait_for_seq(&link, 3);
    let s = link.samples().latest().expect("sample");
    // Wire order p3,p4,p5,p1,p2: the last field is p2.
    assert_eq!(s.pressures.chambers, [4.0, 8.0, 1.0, 2.0]);
    assert_eq!(s.pressures.vacuum, 3.0);
    let health = link.health();
    assert_eq!(health.lines_ok, 3);
    assert_eq!(health.partial_dropped, 1);
    assert_eq!(health.malformed, 0);
}

#[test]
fn a_vanished_port_is_a_counted_read_error() {
    let cup = FakeMighty::start(FakeMightyConfig {
        rate_hz: 100.0,
        ..FakeMightyConfig::default()
    })
    .expect("fake cup");
    let link = open(cup.slave_path());
    wait_for_seq(&link, 2);
    drop(cup);
    wait_until(Duration::from_secs(2), || link.health().read_errors >= 1);
    assert!(!link.health().connected);
}

#[test]
fn the_recorder_takes_raw_pressures_while_on() {
    let cup = FakeMighty::start(FakeMightyConfig {
        rate_hz: 100.0,
        ..FakeMightyConfig::default()
    })
    .expect("fake cup");
    let link = open(cup.slave_path());
    wait_for_seq(&link, 1);
    let recorder = link.recorder();
    recorder.start().expect("start");
    let from = link.samples().latest().expect("sample").seq;
    wait_for_seq(&link, from + 10);
    let rec = recorder.finish();
    assert!(rec.samples.len() >= 9, "{}", rec.samples.len());
    let cal = Calibration::default();
    let (_, p) = rec.samples[0];
    assert!((p.vacuum - 300.0).abs() < 0.01);
    assert_eq!(cal.chamber_forces(&p), [0.0; 4], "no load, no noise");
}
