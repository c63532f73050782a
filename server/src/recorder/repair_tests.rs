use std::collections::BTreeMap;

use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;

use super::*;
use crate::recorder::mcap_out::McapOut;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tandem-repair-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch");
    dir
}

/// Records `k` in `from..to` into `out`.
fn records(out: &mut McapOut, from: u64, to: u64) {
    for k in from..to {
        let r = TelemetryRecord {
            seq: k,
            ..Default::default()
        };
        out.write_record(&r, k as f64 * 0.002).expect("record");
    }
}

/// A trial written as the recorder writes one, killed after `finished`
/// records in finished chunks and `open` more in the open chunk: the
/// writer is forgotten, not dropped, so neither its summary nor what its
/// buffer held reaches the file, as after SIGKILL.
fn killed_trial(dir: &Path, finished: u64, open: u64) -> PathBuf {
    let path = dir.join("killed.mcap");
    let file = File::create(&path).expect("create");
    let trial = BTreeMap::from([("name".to_owned(), "killed".to_owned())]);
    let mut out = McapOut::create_with(file, trial, &Params::default(), 1_765_000_000_000_000_000)
        .expect("mcap");
    records(&mut out, 0, finished);
    out.flush().expect("flush");
    records(&mut out, finished, finished + open);
    std::mem::forget(out);
    path
}

/// Every message of a finished file, through the summary-reading path.
fn messages_of(path: &Path) -> (usize, Vec<String>) {
    let bytes = std::fs::read(path).expect("read");
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("has a summary");
    let mut n = 0;
    for m in mcap::MessageStream::new(&bytes).expect("stream") {
        m.expect("message");
        n += 1;
    }
    let metadata = summary
        .metadata_indexes
        .iter()
        .map(|m| m.name.clone())
        .collect();
    (n, metadata)
}

#[test]
fn a_killed_trial_is_finished_with_every_message_its_file_holds() {
    let dir = scratch("killed");
    // Five record channels a record: 2,000 records is 10,000 messages,
    // far more than the writer's 8 KiB buffer.
    let path = killed_trial(&dir, 1000, 1000);
    assert!(!is_finished(&path).expect("stat"));
    assert!(
        mcap::Summary::read(&std::fs::read(&path).expect("read")).is_err()
            || mcap::Summary::read(&std::fs::read(&path).expect("read")).is_ok_and(|s| s.is_none())
    );
    assert_eq!(unfinished_in(&dir).expect("scan"), vec![path.clone()]);
    let RepairOutcome::Repaired(r) = repair(&path).expect("repair") else {
        panic!("not repaired");
    };
    // Every message of the finished chunks (at least five a record), and
    // of the open one all but what the writer's buffer held when it was
    // killed (a few kilobytes).
    assert!(r.messages - r.from_open_chunk >= 5000, "{r:?}");
    assert!(r.from_open_chunk > 4000, "{r:?}");
    assert!(r.dropped_bytes < 8192, "{r:?}");
    let (n, metadata) = messages_of(&path);
    assert_eq!(n as u64, r.messages);
    assert!(
        metadata.contains(&"params".to_owned()) && metadata.contains(&"trial".to_owned()),
        "{metadata:?}"
    );
    assert!(is_finished(&path).expect("stat"));
    // Finished now: a second repair leaves it.
    assert_eq!(repair(&path).expect("again"), RepairOutcome::Complete);
    assert!(unfinished_in(&dir).expect("scan").is_empty());
    assert!(!path.with_extension("mcap.repairing").exists());
}

#[test]
fn a_file_a_recorder_holds_is_left_alone() {
    let dir = scratch("held");
    let path = killed_trial(&dir, 10, 10);
    let before = std::fs::read(&path).expect("read");
    let held = File::open(&path).expect("open");
    let lock = lock_open_trial(&held).expect("lock");
    assert_eq!(repair(&path).expect("repair"), RepairOutcome::InUse);
    assert_eq!(std::fs::read(&path).expect("read"), before, "untouched");
    drop(lock);
    assert!(matches!(repair(&path), Ok(RepairOutcome::Repaired(_))));
}

#[test]
fn a_file_that_is_not_mcap_is_refused_and_kept() {
    let dir = scratch("garbage");
    let path = dir.join("garbage.mcap");
    std::fs::write(&path, b"not an mcap file at all").expect("write");
    let err = repair(&path).expect_err("refused");
    assert!(err.to_string().contains("MCAP magic"), "{err}");
    assert_eq!(
        std::fs::read(&path).expect("read"),
        b"not an mcap file at all"
    );
    assert!(!path.with_extension("mcap.repairing").exists());
}

#[test]
fn a_cut_in_any_byte_still_gives_a_readable_file() {
    let dir = scratch("cuts");
    let whole = std::fs::read(killed_trial(&dir, 50, 50)).expect("read");
    let mut last = 0;
    for cut in (9..whole.len()).step_by(997) {
        let mut out = std::io::Cursor::new(Vec::new());
        let r = rewrite(&whole[..cut], &mut out).expect("rewrite");
        let bytes = out.into_inner();
        let n = mcap::MessageStream::new(&bytes).expect("stream").count() as u64;
        assert_eq!(n, r.messages, "cut at {cut}");
        assert!(
            r.messages >= last,
            "a longer file never gives fewer messages"
        );
        last = r.messages;
    }
}
