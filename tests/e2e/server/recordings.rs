//! Recordings end to end: a trial is listed and downloadable with its
//! parameter-change event, and a recording survives SIGKILL of the server.

use std::time::{Duration, Instant};

use serde_json::json;

use super::{Served, records_until};
use crate::support::{Csv, Scratch};

async fn start_translate(served: &Served) {
    let (s, b) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "translate", "start_delay_s": 0.0, "move_time_s": 2.0})),
        )
        .await;
    assert_eq!(s, 200, "{b}");
    let (s, b) = served.api("POST", "/api/control/start", None).await;
    assert_eq!((s, b["control"].clone()), (200, json!("running")), "{b}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_trial_is_listed_with_csv_mcap_and_its_events() {
    let scratch = Scratch::new("recordings-list");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let (mut ws, _) = served.telemetry("").await;
    start_translate(&served).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let (s, _) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"k2": 2.5, "bap": false})),
        )
        .await;
    assert_eq!(s, 200);
    tokio::time::sleep(Duration::from_millis(500)).await;
    served.api("POST", "/api/control/stop", None).await;
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "idle" && r["v"][0] == 0.0
    })
    .await;
    // The recorder closes the trial once the ramp reached zero.
    let start = Instant::now();
    let name = loop {
        let (_, list) = served.api("GET", "/api/recordings", None).await;
        let recs = list["recordings"].as_array().cloned().unwrap_or_default();
        if let Some(r) = recs.first()
            && r["files"].as_array().is_some_and(|f| f.len() == 4)
            && std::fs::read(dir.join(format!("{}.mcap", r["name"].as_str().unwrap_or(""))))
                .is_ok_and(|b| mcap::Summary::read(&b).ok().flatten().is_some())
        {
            break r["name"].as_str().expect("name").to_owned();
        }
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "trial not closed: {list}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let (s, csv) = served
        .get_bytes(&format!("/api/recordings/{name}.csv"))
        .await;
    assert_eq!(s, 200);
    let path = scratch.path("trial.csv");
    std::fs::write(&path, &csv).expect("write");
    let csv = Csv::read(&path);
    assert!(
        csv.rows.len() > 400,
        "about a second at 500 Hz: {}",
        csv.rows.len()
    );
    assert_eq!(&csv.header[..3], &["time(sec)", "v_x(m/s)", "v_y(m/s)"]);
    let (s, mcap_bytes) = served
        .get_bytes(&format!("/api/recordings/{name}.mcap"))
        .await;
    assert_eq!(s, 200);
    let summary = mcap::Summary::read(&mcap_bytes)
        .expect("mcap")
        .expect("summary");
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    // Every channel of the one channel list (the record channels,
    // `/events`, and Foxglove's `/tf`, `/scene`, `/log`).
    for t in tandem_core::foxglove::channels::channels().map(|c| c.topic) {
        assert!(topics.contains(&t), "{t} in {topics:?}");
    }
    let events: Vec<serde_json::Value> = mcap::MessageStream::new(&mcap_bytes)
        .expect("stream")
        .filter_map(Result::ok)
        .filter(|m| m.channel.topic == "/events")
        .map(|m| serde_json::from_slice(&m.data).expect("event json"))
        .collect();
    // /events carries every request and mode change too.
    let fields: Vec<&str> = events
        .iter()
        .filter(|e| e["kind"] == "param")
        .filter_map(|e| e["field"].as_str())
        .collect();
    assert_eq!(fields, vec!["k2", "bap"], "{events:?}");
    let kinds: Vec<&str> = events.iter().filter_map(|e| e["kind"].as_str()).collect();
    assert!(
        kinds.contains(&"start") && kinds.contains(&"stop"),
        "{kinds:?}"
    );
    let (s, _) = served.get_bytes("/api/recordings/..%2Fsecret.csv").await;
    assert_eq!(s, 404);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_recording_survives_sigkill() {
    let scratch = Scratch::new("recordings-kill");
    let dir = scratch.path("rec");
    let mut served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    start_translate(&served).await;
    let started = Instant::now();
    tokio::time::sleep(Duration::from_millis(3000)).await;
    let ran_s = started.elapsed().as_secs_f64();
    served.child.kill().expect("SIGKILL");
    let _ = served.child.wait();

    let csv_path = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .expect("a csv");
    // The last line may be cut anywhere, even just after a comma or inside
    // a number, so a field count says nothing: a line is whole when its
    // newline made it to disk.
    let text = std::fs::read_to_string(&csv_path).expect("csv");
    let whole: String = text
        .split_inclusive('\n')
        .filter(|l| l.ends_with('\n'))
        .collect();
    assert!(
        whole.lines().skip(1).all(|l| l.split(',').count() == 44),
        "every whole line has 44 fields (18 of DESIGN §6, 11 of Tandem's, 10 of the trial's own, 5 the links measured)"
    );
    let path = scratch.path("whole.csv");
    std::fs::write(&path, whole).expect("write");
    let csv = Csv::read(&path);
    let last_t = *csv.column("time(sec)").last().expect("rows");
    assert!(
        last_t >= ran_s - 1.0 - 0.25,
        "csv reaches {last_t} s of {ran_s} s"
    );

    let mcap_bytes = std::fs::read(csv_path.with_extension("mcap")).expect("mcap");
    let messages: Vec<_> = mcap::MessageStream::new(&mcap_bytes)
        .expect("the header reads")
        .take_while(Result::is_ok)
        .filter_map(Result::ok)
        .collect();
    let last = messages
        .iter()
        .rfind(|m| m.channel.topic == "/control/command")
        .expect("messages");
    let json: serde_json::Value = serde_json::from_slice(&last.data).expect("json");
    let t = json["t"].as_f64().expect("t");
    assert!(
        t >= ran_s - 1.0 - 0.25,
        "mcap recovers up to {t} s of {ran_s} s"
    );
}
