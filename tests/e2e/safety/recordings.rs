//! Regression tests: no data lost, nothing unbounded written.
//!
//! Two servers on one recordings directory (or a crash and a
//! restart within a second) named their trials alike and `File::create`
//! truncated the earlier one. And `tandem replay` over a log spanning
//! 0 … 1e300 s, or with `--dt 1e-12`, never ended (a u32 tick counter
//! wrapped) and filled the disk.

use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde_json::Value;

use crate::support::served::Served;
use crate::support::{Csv, Scratch, tandem};

/// Sleeps until just after the next whole UTC second, so trials started
/// now begin within the same second (their names carry it).
async fn align_to_a_second() {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .expect("after 1970");
    let to_next = Duration::from_secs(1) - Duration::from_nanos(u64::from(now.subsec_nanos()));
    tokio::time::sleep(to_next + Duration::from_millis(20)).await;
}

/// The `YYYYMMDD-HHMMSS` part of `trial-YYYYMMDD-HHMMSS-NNN`.
fn stamp(name: &str) -> &str {
    name.get(6..21).unwrap_or(name)
}

/// The finished trials in `dir` (every file there, the MCAP with its
/// summary), once there are `n` of them, by name.
async fn finished_trials(served: &Served, dir: &Path, n: usize) -> Vec<String> {
    let start = Instant::now();
    loop {
        let (_, list) = served.api("GET", "/api/recordings", None).await;
        let names: Vec<String> = list["recordings"]
            .as_array()
            .cloned()
            .unwrap_or_default()
            .iter()
            .filter(|r| r["files"].as_array().is_some_and(|f| f.len() == 4))
            .filter_map(|r| r["name"].as_str().map(str::to_owned))
            .filter(|name| {
                std::fs::read(dir.join(format!("{name}.mcap")))
                    .is_ok_and(|b| mcap::Summary::read(&b).ok().flatten().is_some())
            })
            .collect();
        if names.len() >= n {
            return names;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "{n} finished trials expected, the directory has: {list}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A trial's files are whole: every CSV line has the 44 columns, time runs
/// from 0 and strictly increases (two writers in one file would break it),
/// and the MCAP's messages all read.
fn assert_whole(dir: &Path, name: &str, min_rows: usize) {
    let csv = Csv::read(&dir.join(format!("{name}.csv")));
    assert_eq!(csv.header.len(), 44, "{name}");
    assert!(
        csv.rows.iter().all(|r| r.len() == 44),
        "{name}: ragged rows"
    );
    assert!(
        csv.rows.len() >= min_rows,
        "{name}: {} rows, at least {min_rows} expected",
        csv.rows.len()
    );
    let t = csv.column("time(sec)");
    assert!(t[0].abs() < 1e-9, "{name} starts at {}", t[0]);
    assert!(
        t.windows(2).all(|w| w[1] > w[0]),
        "{name}: time does not increase"
    );
    let mcap = std::fs::read(dir.join(format!("{name}.mcap"))).expect("mcap");
    let messages = mcap::MessageStream::new(&mcap)
        .expect("mcap header")
        .collect::<Result<Vec<_>, _>>()
        .unwrap_or_else(|e| panic!("{name}.mcap: {e}"));
    let commands = messages
        .iter()
        .filter(|m| m.channel.topic == "/control/command")
        .count();
    assert_eq!(commands, csv.rows.len(), "{name}: one command per CSV row");
}

async fn start_and_stop(served: &Served, running_for: Duration) -> Value {
    let (s, b) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(s, 200, "{b}");
    tokio::time::sleep(running_for).await;
    let (s, b) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(s, 200, "{b}");
    b
}

/// Tries `scenario` (which returns whether its two trials began in one
/// second, the case that collided) up to three times: a busy machine may
/// push the second trial into the next second, which proves nothing either
/// way. Each try asserts that both trials survive whole.
async fn in_one_second<F: std::future::Future<Output = bool>>(scenario: impl Fn(u32) -> F) {
    for attempt in 0..3 {
        if scenario(attempt).await {
            return;
        }
        eprintln!("try {attempt}: the trials began in different seconds; again");
    }
    panic!("no two trials began within one second in three tries");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_servers_on_one_directory_in_one_second_keep_both_trials() {
    in_one_second(two_servers_once).await;
}

async fn two_servers_once(attempt: u32) -> bool {
    let scratch = Scratch::new(&format!("safety-two-recorders-{attempt}"));
    let dir = scratch.path("rec");
    let flag = dir.to_str().expect("utf8");
    let a = Served::start_args(&["--recordings", flag]);
    let b = Served::start_args(&["--recordings", flag]);
    align_to_a_second().await;
    let running_for = Duration::from_millis(400);
    tokio::join!(
        start_and_stop(&a, running_for),
        start_and_stop(&b, running_for)
    );
    let names = finished_trials(&a, &dir, 2).await;
    assert_eq!(names.len(), 2, "{names:?}");
    for name in &names {
        // 400 ms at 500 Hz is 200 ticks; leave room for a busy machine.
        assert_whole(&dir, name, 100);
    }
    stamp(&names[0]) == stamp(&names[1])
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_restart_within_a_second_of_a_kill_keeps_the_first_trial() {
    in_one_second(restart_once).await;
}

async fn restart_once(attempt: u32) -> bool {
    let scratch = Scratch::new(&format!("safety-restart-recorder-{attempt}"));
    let dir = scratch.path("rec");
    let flag = dir.to_str().expect("utf8");
    let mut first = Served::start_args(&["--recordings", flag]);
    // The second server is up before the first trial, so the restart is
    // quick: its trial begins within the second of the first's.
    let second = Served::start_args(&["--recordings", flag]);
    align_to_a_second().await;
    let (s, b) = first.api("POST", "/api/control/start", None).await;
    assert_eq!(s, 200, "{b}");
    tokio::time::sleep(Duration::from_millis(200)).await;
    first.child.kill().expect("SIGKILL");
    let _ = first.child.wait();
    let csv = std::fs::read_dir(&dir)
        .expect("dir")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .expect("the killed trial's csv");
    let before = std::fs::read(&csv).expect("csv");
    start_and_stop(&second, Duration::from_millis(200)).await;
    let start = Instant::now();
    loop {
        let (_, list) = second.api("GET", "/api/recordings", None).await;
        let n = list["recordings"].as_array().map_or(0, Vec::len);
        if n >= 2 {
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "two trials expected: {list}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let after = std::fs::read(&csv).expect("the killed trial's csv is still there");
    assert!(
        after == before,
        "the killed trial's csv was truncated or written into ({} bytes, then {})",
        before.len(),
        after.len()
    );
    let names = finished_trials(&second, &dir, 1).await;
    let killed_name = csv
        .file_stem()
        .and_then(|s| s.to_str())
        .expect("stem")
        .to_owned();
    assert!(
        !names.contains(&killed_name),
        "the restarted server wrote its own trial: {names:?}"
    );
    assert_whole(&dir, &names[0], 50);
    stamp(&names[0]) == stamp(&killed_name)
}

/// Runs `tandem replay` with `args`; it must end within 10 s (the old code
/// never ended: killed and failed here).
fn replay_quickly(args: &[&std::ffi::OsStr]) -> Output {
    let mut child: Child = tandem()
        .arg("replay")
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("tandem replay");
    let start = Instant::now();
    while child.try_wait().expect("try_wait").is_none() {
        if start.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("tandem replay {args:?} still running after 10 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn write_input(path: &Path, times: &[&str]) {
    let mut text = String::from("time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n");
    for t in times {
        text.push_str(&format!("{t},5,0,0,-5,-5,-5,-5\n"));
    }
    std::fs::write(path, text).expect("write input");
}

fn assert_refused_with_nothing_written(out: &Output, output: &Path, words: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "refused: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for w in words {
        assert!(stderr.contains(w), "the error names {w:?}: {stderr}");
    }
    assert!(
        !output.exists(),
        "nothing written, not even an empty {}",
        output.display()
    );
}

#[test]
fn replay_of_a_log_spanning_1e300_s_is_refused_quickly_and_writes_nothing() {
    let scratch = Scratch::new("safety-replay-span");
    let (input, output) = (scratch.path("in.csv"), scratch.path("out.csv"));
    write_input(&input, &["0", "1e300"]);
    let start = Instant::now();
    let out = replay_quickly(&[
        "--input".as_ref(),
        input.as_os_str(),
        "--output".as_ref(),
        output.as_os_str(),
    ]);
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert_refused_with_nothing_written(&out, &output, &["max_ticks", "--max-ticks", "43200000"]);
}

#[test]
fn replay_with_dt_1e_12_is_refused_quickly_and_writes_nothing() {
    let scratch = Scratch::new("safety-replay-dt");
    let (input, output) = (scratch.path("in.csv"), scratch.path("out.csv"));
    write_input(&input, &["0", "0.01"]);
    for dt in ["1e-12", "0", "NaN", "-0.002", "10"] {
        let out = replay_quickly(&[
            "--input".as_ref(),
            input.as_os_str(),
            "--output".as_ref(),
            output.as_os_str(),
            format!("--dt={dt}").as_ref(),
        ]);
        assert_refused_with_nothing_written(&out, &output, &["`dt`", "--dt"]);
    }
    // A tick limit of the caller's own: 6 ticks needed (0 … 10 ms), 5 allowed.
    let out = replay_quickly(&[
        "--input".as_ref(),
        input.as_os_str(),
        "--output".as_ref(),
        output.as_os_str(),
        "--max-ticks=5".as_ref(),
    ]);
    assert_refused_with_nothing_written(&out, &output, &["`max_ticks` = 5"]);
    let out = replay_quickly(&[
        "--input".as_ref(),
        input.as_os_str(),
        "--output".as_ref(),
        output.as_os_str(),
        "--max-ticks=6".as_ref(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(Csv::read(&output).rows.len(), 6);
}

#[test]
fn sim_with_an_absurd_sensor_rate_is_refused_and_writes_nothing() {
    // The same class of input for `tandem sim`: its length is bounded
    // (`duration_s` ≤ 3600 s), but `--sensor-hz 1e300` overflowed the
    // sensor's sample index mid-run (a panic, a half-written log).
    let scratch = Scratch::new("safety-sim-rate");
    let output = scratch.path("run.csv");
    let start = Instant::now();
    let out = crate::support::run(
        tandem()
            .args([
                "sim",
                "--scenario",
                "translate",
                "--sensor-hz",
                "1e300",
                "--output",
            ])
            .arg(&output),
    );
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    assert_refused_with_nothing_written(&out, &output, &["sensor_hz", "--sensor-hz", "10000"]);
}
