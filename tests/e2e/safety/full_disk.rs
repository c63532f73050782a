//! A full disk is a fault: the recordings file system filled 4.8 s into a
//! trial, the server logged an I/O error, control stayed `running`, the
//! state said nothing and the next start was accepted onto empty files.
//! Now the trial is stopped (ramped), `/api/state` says why, and a start
//! is refused while the recorder cannot write or the free space would not
//! hold `min_free_minutes` of trial. The full disk is a 1 MiB tmpfs (the
//! mount needs root: it fails under `CI=true` without it, and says
//! SKIPPED loudly elsewhere).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use crate::support::Scratch;
use crate::support::served::{Served, serve_command};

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
            .arg(&disk.0),
    );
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
