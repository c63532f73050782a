//! Only regular files of the recordings directory are read: a FIFO named
//! like a trial hung a fit request (its blocking thread waited in
//! `open()`), and a symlink out of the directory was followed, so the API
//! answered on any file the server could read. Now each is refused at
//! once, and the listing does not show them.

use std::time::{Duration, Instant};

use serde_json::json;

use crate::support::Scratch;
use crate::support::served::Served;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fifo_or_a_symlink_named_like_a_trial_is_refused_at_once() {
    let scratch = Scratch::new("recording-files");
    let dir = scratch.path("recordings");
    std::fs::create_dir_all(&dir).expect("recordings dir");
    let outside = scratch.path("secret.csv");
    std::fs::write(&outside, "time(sec),dt(sec)\n0,0.002\n").expect("secret");
    let fifo = "trial-20260101-000000-001";
    for ext in ["csv", "trial.json"] {
        let made = std::process::Command::new("mkfifo")
            .arg(dir.join(format!("{fifo}.{ext}")))
            .status()
            .expect("mkfifo");
        assert!(made.success(), "mkfifo");
    }
    let link = "trial-20260101-000000-002";
    for ext in ["csv", "mcap", "trial.json"] {
        std::os::unix::fs::symlink(&outside, dir.join(format!("{link}.{ext}"))).expect("symlink");
    }
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf-8")]);

    let started = Instant::now();
    for trial in [fifo, link] {
        let (status, body) = served
            .api(
                "POST",
                "/api/calibration/bap",
                Some(json!({"trial": trial})),
            )
            .await;
        assert_eq!(status, 422, "a fit of {trial}: {body}");
        assert_eq!(body["field"], "trial", "{body}");
        for file in [
            format!("{trial}.csv"),
            format!("{trial}.csv?columns=authors"),
            trial.to_owned(),
        ] {
            let (status, body) = served
                .api("GET", &format!("/api/recordings/{file}"), None)
                .await;
            assert_eq!(status, 404, "GET {file}: {body}");
        }
    }
    let (status, list) = served.api("GET", "/api/recordings", None).await;
    assert_eq!(status, 200, "{list}");
    assert_eq!(
        list["recordings"],
        json!([]),
        "neither is a trial's file: {list}"
    );
    // Each was refused without waiting on the FIFO (a blocked open never
    // returns).
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "{:?}",
        started.elapsed()
    );
    // The server still answers, its blocking threads free.
    let (status, _) = served.api("GET", "/api/state", None).await;
    assert_eq!(status, 200);
}
