//! Regression test: after SIGKILL, a trial's MCAP had no summary, and the
//! official Python reader's `make_reader` read 0 of its messages (its
//! `StreamReader` read thousands). `tandem trials repair` and the next
//! server start now finish such a file, and the default reader reads every
//! message the file held, and those of the chunk that was open besides.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::support::served::Served;
use crate::support::{Scratch, python, run, tandem};

/// Both official ways to read a file, as one JSON object: what
/// `make_reader` (seeks to the summary, the default) and `StreamReader`
/// (front to back) read, or the error each raised.
const READERS: &str = r#"
import json, sys
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Message

out = {}
try:
    with open(sys.argv[1], "rb") as f:
        out["default"] = sum(1 for _ in make_reader(f).iter_messages())
except Exception as e:
    out["default_error"] = f"{type(e).__name__}: {e}"
n = 0
try:
    with open(sys.argv[1], "rb") as f:
        for r in StreamReader(f, skip_magic=False).records:
            n += isinstance(r, Message)
except Exception as e:
    out["stream_error"] = f"{type(e).__name__}: {e}"
out["stream"] = n
print(json.dumps(out))
"#;

fn read_both(python: &Path, mcap: &Path) -> Value {
    let out = run(std::process::Command::new(python)
        .args(["-c", READERS])
        .arg(mcap));
    assert!(
        out.status.success(),
        "the readers: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// A trial run for a few seconds, then the server killed: its MCAP.
async fn killed_trial(dir: &Path) -> PathBuf {
    let before: Vec<PathBuf> = mcaps(dir);
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let (s, b) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(s, 200, "{b}");
    // Past a flush or two (every 2 s), so finished chunks are on disk.
    tokio::time::sleep(Duration::from_millis(4500)).await;
    drop(served); // SIGKILL
    let new: Vec<PathBuf> = mcaps(dir)
        .into_iter()
        .filter(|p| !before.contains(p))
        .collect();
    assert_eq!(new.len(), 1, "one new trial: {new:?}");
    new[0].clone()
}

fn mcaps(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_killed_trial_is_finished_by_repair_and_at_the_next_start() {
    let Some(python) = python() else {
        return;
    };
    let scratch = Scratch::new("killed-trial");
    let dir = scratch.path("rec");
    std::fs::create_dir_all(&dir).expect("dir");

    // The defect: the default reader reads nothing of a killed trial.
    let first = killed_trial(&dir).await;
    let damaged = read_both(&python, &first);
    let streamed = damaged["stream"].as_u64().expect("stream count");
    assert!(streamed > 1000, "the file holds messages: {damaged}");
    assert_ne!(damaged["default"].as_u64(), Some(streamed), "{damaged}");

    // `tandem trials repair` finishes it.
    let out = run(tandem().args(["trials", "repair", "--json"]).arg(&dir));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).expect("one JSON line");
    assert_eq!(report["outcome"], "repaired", "{report}");
    let repaired = read_both(&python, &first);
    let default = repaired["default"]
        .as_u64()
        .expect("the default reader reads it");
    assert!(
        default >= streamed,
        "every message written: {repaired} vs {damaged}"
    );
    assert_eq!(repaired["stream"].as_u64(), Some(default), "{repaired}");
    assert_eq!(report["messages"].as_u64(), Some(default), "{report}");
    eprintln!("killed trial: before {damaged}, after {repaired}; {report}");
    // Finished files are left as they are.
    let again = run(tandem().args(["trials", "repair", "--json"]).arg(&first));
    let again: Value = serde_json::from_slice(&again.stdout).expect("JSON");
    assert_eq!(again["outcome"], "complete", "{again}");

    // The next start finishes a killed trial by itself.
    let second = killed_trial(&dir).await;
    let damaged = read_both(&python, &second);
    assert_ne!(damaged["default"], damaged["stream"], "{damaged}");
    let _served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let start = Instant::now();
    let finished = loop {
        let got = read_both(&python, &second);
        if got["default"].as_u64().is_some_and(|n| n > 1000) {
            break got;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "not repaired at start: {got}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(finished["default"], finished["stream"], "{finished}");
}
