//! BAP fits are bounded: each held its whole log, and eight at once of a
//! 1 h log took the server from 42 MB to 2.7 GB. Now at most two run (a
//! fit asked for beyond them is a 503 at once, never a queue), and each
//! reads its log in one pass holding one row, so a long log costs no more
//! memory than a short one.

use serde_json::{Value, json};

use crate::support::served::Served;
use crate::support::{Scratch, tandem};

/// A recordings folder in `scratch` holding `name`, a simulated arc of
/// `seconds` (500 rows a second), and a server on it.
fn served_with_log(scratch: &Scratch, name: &str, seconds: u32) -> Served {
    let dir = scratch.path("recordings");
    std::fs::create_dir_all(&dir).expect("recordings");
    let made = tandem()
        .args([
            "sim",
            "--scenario",
            "arc",
            "--duration",
            &seconds.to_string(),
            "--output",
        ])
        .arg(dir.join(format!("{name}.csv")))
        .output()
        .expect("tandem sim");
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    Served::start_args(&["--recordings", dir.to_str().expect("utf-8")])
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// The heavy tests' turn is held for the whole test (two fits take both
// cores); no task of this runtime waits for it.
#[allow(clippy::await_holding_lock)]
async fn eight_fits_at_once_run_two_and_the_rest_are_told_to_retry() {
    let _turn = crate::support::heavy();
    let scratch = Scratch::new("fit-pool");
    let name = "trial-20260101-000000-001";
    // Two minutes of a simulated arc: 60,000 rows, a fit of about half a
    // second on this build.
    let served = served_with_log(&scratch, name, 120);

    let body = json!({"trial": name});
    let fits = (0..8).map(|_| served.api("POST", "/api/calibration/bap", Some(body.clone())));
    let answers: Vec<(u16, Value)> = futures_util::future::join_all(fits).await;
    let busy: Vec<&Value> = answers
        .iter()
        .filter(|(s, _)| *s == 503)
        .map(|(_, b)| b)
        .collect();
    let fitted: Vec<&(u16, Value)> = answers.iter().filter(|(s, _)| *s != 503).collect();
    eprintln!(
        "8 fits at once: {} ran, {} answered 503",
        fitted.len(),
        busy.len()
    );
    // All eight arrive within milliseconds of each other, well inside a
    // fit: the pool's two run, the others are refused.
    assert_eq!(fitted.len(), 2, "the pool runs two: {answers:?}");
    assert_eq!(busy.len(), 6, "the rest are refused: {answers:?}");
    for b in &busy {
        let why = b["error"].as_str().unwrap_or_default();
        assert!(why.contains("try again"), "{b}");
    }
    // Every fit that ran gave the same answer.
    assert!(fitted.windows(2).all(|w| w[0] == w[1]), "{fitted:?}");
    // Once they have answered the pool is free again.
    let (status, again) = served
        .api("POST", "/api/calibration/bap", Some(body.clone()))
        .await;
    assert_eq!((status, &again), (fitted[0].0, &fitted[0].1));
}

/// The server's peak resident size (kB), from the kernel's own account.
fn peak_rss_kb(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// As above: the heavy tests' turn for the whole test.
#[allow(clippy::await_holding_lock)]
async fn two_fits_of_a_long_log_hold_no_log_in_memory() {
    let _turn = crate::support::heavy();
    let scratch = Scratch::new("fit-memory");
    let name = "trial-20260101-000000-002";
    // Ten minutes of a simulated arc: 300,000 rows. Held whole, as before,
    // a fit took about 50 MB of it.
    let served = served_with_log(&scratch, name, 600);
    // Settled first: the peak of start-up is not the fits'.
    let (status, _) = served.api("GET", "/api/state", None).await;
    assert_eq!(status, 200);
    let before = peak_rss_kb(served.child.id());
    let body = json!({"trial": name});
    let fits = (0..2).map(|_| served.api("POST", "/api/calibration/bap", Some(body.clone())));
    let answers: Vec<(u16, Value)> = futures_util::future::join_all(fits).await;
    assert!(
        answers.iter().all(|(s, _)| *s != 503),
        "both ran: {answers:?}"
    );
    let grew_kb = peak_rss_kb(served.child.id()).saturating_sub(before);
    eprintln!(
        "two fits of a 300,000-row log: peak RSS grew {grew_kb} kB; {:?}",
        answers[0]
    );
    assert!(
        grew_kb < 30_000,
        "two fits grew the server's peak by {grew_kb} kB: they hold the log"
    );
}
