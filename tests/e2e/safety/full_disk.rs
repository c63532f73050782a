//! A full disk is a fault: the recordings file system filled 4.8 s into a
//! trial, the server logged an I/O error, control stayed `running`, the
//! state said nothing and the next start was accepted onto empty files.
//! Now the trial is stopped (ramped); `/api/state`, every telemetry record
//! (`fault`), Foxglove's `/events` and the trial file say why (the file
//! also up to when it holds every tick); and a start is refused while the
//! recorder cannot write or the free space would not hold
//! `min_free_minutes` of trial. The full disk is a 1 MiB tmpfs (the
//! mount needs root: it fails under `CI=true` without it, and says
//! SKIPPED loudly elsewhere).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

use crate::support::Scratch;
use crate::support::served::{Served, serve_command};
use crate::support::ws::{Ws, records_until};

/// A Foxglove session subscribed to `/events` only.
async fn events_client(url: &str) -> Ws {
    let mut ws = crate::support::ws::foxglove(url, "foxglove.sdk.v1")
        .await
        .expect("a Foxglove session");
    let id = crate::support::ws::advertised(&mut ws)
        .await
        .iter()
        .find(|c| c["topic"] == "/events")
        .map(|c| c["id"].clone())
        .expect("an /events channel");
    let sub = json!({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": id}]});
    ws.send(Message::Text(sub.to_string().into()))
        .await
        .expect("subscribe");
    ws
}

/// The first `/events` message whose JSON satisfies `pred`, within `within`.
async fn event_until(
    ws: &mut Ws,
    within: Duration,
    pred: impl Fn(&Value) -> bool,
) -> Option<Value> {
    let start = Instant::now();
    while start.elapsed() < within {
        let Ok(Some(Ok(Message::Binary(b)))) =
            tokio::time::timeout(Duration::from_millis(500), ws.next()).await
        else {
            continue;
        };
        if b.len() > 13
            && let Ok(v) = serde_json::from_slice::<Value>(&b[13..])
            && pred(&v)
        {
            return Some(v);
        }
    }
    None
}

/// A mounted tmpfs, unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> Option<Self> {
        std::fs::create_dir_all(dir).expect("mount point");
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        if ok {
            return Some(Self(dir.to_owned()));
        }
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "mounting a tmpfs failed: the full-disk test needs root"
        );
        eprintln!(
            "\n*** SKIPPED: mounting a tmpfs needs root; under CI=true this test fails ***\n"
        );
        None
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_stops_the_trial_and_refuses_the_next_start() {
    let scratch = Scratch::new("full-disk");
    let Some(disk) = SmallDisk::mount(&scratch.path("recordings"), "1m") else {
        return;
    };
    // No free-space rule here: the disk is meant to fill mid-trial.
    let config = scratch.path("tandem.toml");
    std::fs::write(&config, "[recordings]\nmin_free_minutes = 0\n").expect("config");
    let served = Served::spawn(
        serve_command("127.0.0.1:0")
            .arg("--config")
            .arg(&config)
            .arg("--recordings")
            .arg(&disk.0)
            .args(["--foxglove", "127.0.0.1:0"]),
    );
    let mut events = events_client(served.foxglove.as_deref().expect("port")).await;
    let (mut telemetry, _) = served.telemetry("").await;
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200, "{body}");
    // About 0.7 MB/s of trial: 1 MiB is full within two seconds, and
    // the stop follows the failure.
    let failed = served
        .state_until(Duration::from_secs(30), |s| {
            s["recording_failed"].is_string()
        })
        .await;
    let why = failed["recording_failed"].as_str().expect("why");
    assert!(why.contains("No space left"), "{why}");
    served
        .state_until(Duration::from_secs(3), |s| s["control"] == "idle")
        .await;
    // Every client sees it: each record's fault, Foxglove's /events.
    let faulted = records_until(&mut telemetry, Duration::from_secs(5), |r| {
        r["fault"] == "recording_failed"
    })
    .await;
    assert!(
        faulted
            .last()
            .is_some_and(|r| r["fault"] == "recording_failed"),
        "telemetry records carry the fault"
    );
    let event = event_until(&mut events, Duration::from_secs(5), |e| {
        e["kind"] == "fault" && e["to"] == "recording_failed"
    })
    .await;
    assert!(event.is_some(), "Foxglove's /events has the fault");
    // The trial file says why and up to when the files hold.
    let trial_json = std::fs::read_dir(&disk.0)
        .expect("list")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".trial.json"))
        .expect("a trial file");
    let trial: Value =
        serde_json::from_slice(&std::fs::read(&trial_json).expect("read")).expect("JSON");
    let note = &trial["recording_failed"];
    assert!(
        note["reason"]
            .as_str()
            .is_some_and(|r| r.contains("No space left")),
        "{note}"
    );
    let (failed_at, whole_until) = (note["failed_at_s"].as_f64(), note["whole_until_s"].as_f64());
    assert!(
        failed_at > Some(0.5) && whole_until <= failed_at && whole_until > Some(0.0),
        "{note}"
    );

    // Still full: the next start is refused, naming the recorder.
    let (status, err) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "a start onto a full disk: {err}");
    let rule = err["rule"].as_str().unwrap_or_default();
    assert!(rule.contains("cannot write"), "{err}");
    let (_, s) = served.api("GET", "/api/state", None).await;
    assert_eq!(s["control"], "idle");

    // Space again (the trial's files removed): a start is taken and the
    // failure cleared.
    for entry in std::fs::read_dir(&disk.0).expect("list") {
        let _ = std::fs::remove_file(entry.expect("entry").path());
    }
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200, "{body}");
    let (_, s) = served.api("GET", "/api/state", None).await;
    assert!(s["recording_failed"].is_null(), "{s}");
    let (status, _) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_start_is_refused_when_the_free_space_holds_too_little_trial() {
    let scratch = Scratch::new("low-space");
    let Some(disk) = SmallDisk::mount(&scratch.path("recordings"), "1m") else {
        return;
    };
    // The default rule: 10 minutes of trial, far more than 1 MiB.
    let served = Served::start_args(&["--recordings", disk.0.to_str().expect("utf-8")]);
    let (status, err) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "{err}");
    let rule = err["rule"].as_str().unwrap_or_default();
    assert!(rule.contains("recordings.min_free_minutes"), "{err}");
    let (_, s) = served.api("GET", "/api/state", None).await;
    assert_eq!(s["control"], "idle");
}
