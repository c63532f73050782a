//! A live trial's MCAP in the official Python reader ("open in
//! every tool"): the `mcap` package (`mcap.reader.make_reader`), as
//! Lichtblick and Foxglove's own tools read it. A sim trial with a
//! parameter change is recorded by the real binary; the reader must decode
//! every message as JSON, find one message per CSV row on each record
//! channel, a file whose smallest chunk start time is its first message's
//! log time (a chunk of only schemas started at 0: a 57-year timeline), no
//! chunk without messages, and metadata values that are plain strings.
//!
//! It runs with the project's Python, `target/pyenv` (made by
//! `scripts/prerequisites.sh` from `scripts/python-requirements.txt`);
//! without it the test fails under `CI=true` and says SKIPPED loudly
//! elsewhere.

use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::support::served::Served;
use crate::support::{Scratch, python, run};

/// The five channels written once per record (`/events` is the sixth).
const RECORD_TOPICS: [&str; 5] = [
    "/control/command",
    "/sensor/chambers",
    "/barrier",
    "/pose",
    "/links",
];

/// Reads the file with the official reader and prints what the test
/// checks, as one JSON object.
const READER: &str = r#"
import json, sys
from mcap.reader import make_reader

out = {"topics": {}, "undecodable": [], "off_schema": [], "bad_schemas": [],
       "first_log_time": None, "min_log_time": None}
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    summary = reader.get_summary()
    schemas = {}
    for sid, s in summary.schemas.items():
        try:
            schemas[sid] = json.loads(s.data)
        except ValueError as e:
            out["bad_schemas"].append(f"{s.name}: {e}")
    for schema, channel, message in reader.iter_messages(log_time_order=False):
        topic = channel.topic
        out["topics"][topic] = out["topics"].get(topic, 0) + 1
        if out["first_log_time"] is None:
            out["first_log_time"] = message.log_time
        if out["min_log_time"] is None or message.log_time < out["min_log_time"]:
            out["min_log_time"] = message.log_time
        try:
            value = json.loads(message.data)
        except ValueError as e:
            out["undecodable"].append(f"{topic} #{message.sequence}: {e}")
            continue
        s = schemas.get(schema.id, {}) if schema else {}
        props = set(s.get("properties", {}))
        keys = set(value) if isinstance(value, dict) else set()
        missing = set(s.get("required", [])) - keys
        if not isinstance(value, dict) or keys - props or missing:
            out["off_schema"].append(f"{topic}: {sorted(keys - props)} {sorted(missing)}")
    out["chunks"] = [
        {"start": c.message_start_time, "end": c.message_end_time,
         "channels": len(c.message_index_offsets)}
        for c in summary.chunk_indexes
    ]
    out["statistics_start"] = summary.statistics.message_start_time
    out["metadata"] = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    out["undecodable"] = out["undecodable"][:10]
    out["off_schema"] = out["off_schema"][:10]
print(json.dumps(out))
"#;

/// The trial's stem, once its MCAP has its summary (the trial ended).
async fn finished_trial(served: &Served, dir: &Path) -> String {
    let start = Instant::now();
    loop {
        let finished = std::fs::read_dir(dir).ok().and_then(|entries| {
            entries.filter_map(Result::ok).find_map(|e| {
                let path = e.path();
                let stem = path.file_stem()?.to_str()?.to_owned();
                (path.extension()? == "mcap"
                    && std::fs::read(&path)
                        .is_ok_and(|b| mcap::Summary::read(&b).ok().flatten().is_some()))
                .then_some(stem)
            })
        });
        if let Some(name) = finished {
            return name;
        }
        let (_, state) = served.api("GET", "/api/state", None).await;
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "no finished trial in {}; state {state}",
            dir.display()
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_live_trial_reads_in_the_official_python_mcap_reader() {
    let Some(python) = python() else {
        return;
    };
    let scratch = Scratch::new("recordings-python");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let (s, b) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(s, 200, "{b}");
    tokio::time::sleep(Duration::from_millis(500)).await;
    let (s, b) = served
        .api("PATCH", "/api/params", Some(json!({"bap": false})))
        .await;
    assert_eq!(s, 200, "{b}");
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (s, b) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(s, 200, "{b}");
    let name = finished_trial(&served, &dir).await;

    let mcap_path = dir.join(format!("{name}.mcap"));
    let out = run(std::process::Command::new(&python)
        .args(["-c", READER])
        .arg(&mcap_path));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the Python reader failed: {stderr}");
    let got: Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("reader output: {e}: {stderr}"));

    // Every message decodes as JSON and has its schema's fields; every
    // schema is JSON.
    for key in ["undecodable", "off_schema", "bad_schemas"] {
        assert_eq!(got[key], json!([]), "{key}: {got}");
    }
    // One message per CSV row on each record channel.
    let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).expect("csv");
    let rows = csv.lines().skip(1).filter(|l| !l.trim().is_empty()).count();
    assert!(rows >= 200, "{rows} rows for 800 ms at 500 Hz");
    for topic in RECORD_TOPICS {
        assert_eq!(
            got["topics"][topic].as_u64(),
            Some(rows as u64),
            "{topic}: one message per CSV row ({rows}): {}",
            got["topics"]
        );
    }
    let record_messages: u64 = RECORD_TOPICS
        .iter()
        .filter_map(|t| got["topics"][*t].as_u64())
        .sum();
    assert_eq!(record_messages, rows as u64 * 5, "rows × channels");
    // `/events` holds the events list's lines, the `bap` change among them.
    let events = std::fs::read_to_string(dir.join(format!("{name}.events.jsonl"))).expect("events");
    let lines = events.lines().filter(|l| !l.trim().is_empty()).count();
    assert!(
        events.contains("\"bap\""),
        "the PATCH is an event: {events}"
    );
    assert_eq!(
        got["topics"]["/events"].as_u64(),
        Some(lines as u64),
        "{}",
        got["topics"]
    );

    // The file starts at its first message: the smallest chunk start time
    // is the first message's log time, and no chunk is without messages.
    let first = got["first_log_time"].as_u64().expect("a first message");
    assert_eq!(got["min_log_time"].as_u64(), Some(first), "{got}");
    let chunks = got["chunks"].as_array().expect("chunk indexes");
    assert!(!chunks.is_empty(), "{got}");
    let min_start = chunks.iter().filter_map(|c| c["start"].as_u64()).min();
    assert_eq!(min_start, Some(first), "chunks {chunks:?}");
    for c in chunks {
        assert!(
            c["channels"].as_u64() > Some(0),
            "a chunk without messages: {c}"
        );
    }
    assert_eq!(got["statistics_start"].as_u64(), Some(first));

    // Metadata values are plain strings, not JSON texts.
    let meta = &got["metadata"];
    assert_eq!(meta["params"]["damping_mode"], "variable", "{meta}");
    assert_eq!(
        meta["params"]["bap"], "true",
        "the set at the start: {meta}"
    );
    assert_eq!(meta["trial"]["name"], name.as_str(), "{meta}");
    for (record, values) in meta.as_object().expect("metadata records") {
        for (key, value) in values.as_object().expect("a map") {
            let text = value.as_str().expect("a string");
            assert!(
                !(text.starts_with('"') && text.ends_with('"')),
                "{record}.{key} keeps its JSON quotes: {text}"
            );
        }
    }
}
