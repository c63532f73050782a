//! Regression tests: under a common 1024-descriptor
//! limit, 1,100 idle connections without a token made
//! `POST /api/control/estop` time out (`accept error: Too many open
//! files`), and a connection that never finished its request head was
//! never closed. Now the connections are capped below the descriptor
//! limit, the oldest quiet one gives way to a newcomer, and heads and
//! idle connections have their own timeouts.

use std::io::{ErrorKind, Read, Write};
use std::net::TcpStream;
use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::support::served::{Served, TOKEN, serve_command};
use crate::support::{Scratch, run, tandem};

/// `tandem serve` with RLIMIT_NOFILE soft = hard = 1024 (the common
/// default soft limit; the hard one too, so the server cannot raise it)
/// and `[server]` settings from `toml`.
fn serve_with_1024_descriptors(scratch: &Scratch, toml: &str) -> Served {
    let config = scratch.path("tandem.toml");
    std::fs::write(&config, toml).expect("write config");
    let mut cmd = Command::new("sh");
    cmd.args(["-c", "ulimit -n 1024 && exec \"$@\"", "sh"])
        .arg(tandem().get_program())
        .args(serve_command("127.0.0.1:0").get_args())
        .arg("--config")
        .arg(&config);
    Served::spawn(&mut cmd)
}

/// The best of three tries is not enough here: an e-stop that does not get
/// in once is the defect. Every one of the 15 e-stops must answer 200, and
/// their median (robust to a 2-core CI machine's scheduling hiccups) must
/// be under 100 ms. Before the fix every one timed out.
#[test]
fn an_estop_answers_in_100_ms_past_1100_idle_and_32_slow_connections_at_1024_descriptors() {
    let scratch = Scratch::new("resources-flood");
    // Default settings: the old server accepts the file too.
    let served = serve_with_1024_descriptors(&scratch, "");
    // The flood is this build's bench, whichever server is under test.
    let out = run(Command::new(env!("CARGO_BIN_EXE_tandem")).args([
        "bench",
        "flood",
        "--target",
        &served.addr,
        "--token",
        TOKEN,
        "--idle",
        "1100",
        "--websockets",
        "0",
        "--slow",
        "32",
        "--tries",
        "15",
        "--pause-ms",
        "20",
        "--json",
    ]));
    assert!(
        out.status.success(),
        "bench flood: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).expect("JSON report");
    assert_eq!(
        report["idle"]["open"], 1100,
        "the flood connected: {report}"
    );
    assert_eq!(
        report["answered"], report["tries"],
        "every e-stop answered 200: {report}"
    );
    let p50 = report["estop_ms"]["p50"].as_f64().expect("p50");
    assert!(p50 < 100.0, "median e-stop answer {p50} ms: {report}");
    let c = &report["connections"];
    let limit = c["descriptor_limit"].as_u64().expect("descriptor_limit");
    let max = c["max"].as_u64().expect("max");
    assert_eq!(limit, 1024, "{c}");
    assert!(max < limit, "the cap leaves descriptors free: {c}");
    assert!(c["open"].as_u64().expect("open") <= max, "{c}");
    assert!(
        c["evicted_idle"].as_u64().expect("evicted_idle") >= 1100 - max,
        "quiet connections gave way: {c}"
    );
    assert_eq!(c["accept_errors"], 0, "never out of descriptors: {c}");
}

/// Sends `head` one byte every 100 ms (never completing it when `trickle`)
/// or nothing, and returns how long the server took to close the
/// connection, or `None` if it was still open after `within`.
fn closed_after(addr: &str, trickle: bool, within: Duration) -> Option<Duration> {
    let head = b"GET /api/health HTTP/1.1\r\nHost: x\r\nX-Slow: aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa";
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_millis(100)))
        .expect("timeout");
    let start = Instant::now();
    let mut buf = [0u8; 256];
    let mut at = 0;
    while start.elapsed() < within {
        if trickle && s.write_all(&head[at % head.len()..][..1]).is_err() {
            return Some(start.elapsed());
        }
        at += 1;
        match s.read(&mut buf) {
            Ok(0) => return Some(start.elapsed()),
            Ok(_) => panic!("a reply to an incomplete head"),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => return Some(start.elapsed()),
        }
    }
    None
}

/// A head trickled a byte at a time (slowloris) is closed after the header
/// timeout (1 s here, well before the idle timeout would close it), a
/// silent connection after the idle timeout (3 s here), and both are
/// counted. Before the fix neither was ever closed. The windows leave
/// 1.5 s for a loaded CI machine.
#[test]
fn a_slow_head_is_closed_after_the_header_timeout_and_a_silent_one_after_the_idle_timeout() {
    let scratch = Scratch::new("resources-timeouts");
    let served = serve_with_1024_descriptors(
        &scratch,
        "[server]\nheader_timeout_ms = 1000\nidle_timeout_ms = 3000\n",
    );
    let within = Duration::from_secs(6);
    let slow = {
        let addr = served.addr.clone();
        std::thread::Builder::new()
            .name("e2e-slowloris".into())
            .spawn(move || closed_after(&addr, true, within))
            .expect("slow client thread")
    };
    let silent = closed_after(&served.addr, false, within);
    let slow = slow.join().expect("slow client");
    let slow = slow.expect("the slow head was closed");
    assert!(
        (Duration::from_millis(900)..Duration::from_millis(2500)).contains(&slow),
        "slow head closed after {slow:?}, header timeout 1 s"
    );
    let silent = silent.expect("the silent connection was closed");
    assert!(
        (Duration::from_millis(2900)..Duration::from_millis(4500)).contains(&silent),
        "silent connection closed after {silent:?}, idle timeout 3 s"
    );
    let (status, state) = served.api_blocking("GET", "/api/state", None);
    assert_eq!(status, 200, "{state}");
    let c = &state["connections"];
    assert!(c["header_timeouts"].as_u64() >= Some(1), "{c}");
    assert!(c["idle_timeouts"].as_u64() >= Some(1), "{c}");
}
