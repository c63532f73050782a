//! Regression tests: the robot link and the stand-ins.
//!
//! With the robot dead, a replayed HighState kept the link `ok`
//! (the link filtered by IP only and had no freshness check). Here the real
//! `tandem serve --backend go1` talks to the stand-in robot through a relay
//! that records the last HighState it passed on; the robot is then killed
//! and the recorded bytes are sent to the server, from another port of the
//! same IP, or from the robot's own address and port. Either way the link
//! must go stale within its 100 ms limit and the loop must command zero.
//!
//! And `fake-mighty --rate-hz 1e-300` panicked; the stand-ins'
//! flags now answer out-of-range values with a clap error.

// Commands are compared bit for bit on purpose.
#![allow(clippy::float_cmp)]

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde_json::Value;
use tandem_core::go1::{HIGH_STATE_LEN, HighCmd, Mode};
use tandem_standins::fake_go1::{FakeGo1Config, FakeGo1Peer};
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};
use tandem_standins::simulated_cup::CupInput;

use crate::hardware::rig::{exclusive, f, records_until, serve_go1, start_running, v_of};
use crate::support::served::Served;
use crate::support::{run, tandem};

/// What the relay does with the robot's traffic.
const FORWARD: u8 = 0;
/// The robot is dead: nothing is forwarded either way.
const DEAD: u8 = 1;
/// The robot is dead and the relay's own socket (the robot's configured
/// address and port) sends the recorded HighState every 2 ms.
const REPLAY_FROM_ROBOT_PORT: u8 = 2;

#[derive(Default)]
struct RelayShared {
    stop: AtomicBool,
    mode: AtomicU8,
    /// The last HighState passed on to the server, as it was on the wire.
    last_state: Mutex<Option<Vec<u8>>>,
    /// The server's address (where its HighCmds come from).
    server: Mutex<Option<SocketAddr>>,
    /// Every HighCmd the server sent, with when it arrived.
    cmds: Mutex<Vec<(Instant, HighCmd)>>,
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A UDP relay standing where the server thinks the robot is: commands go
/// on to the stand-in robot, states come back, and the last state is kept.
struct Relay {
    front_addr: SocketAddr,
    shared: Arc<RelayShared>,
    threads: Vec<JoinHandle<()>>,
}

impl Relay {
    fn start(robot: SocketAddr) -> Self {
        let front = UdpSocket::bind("127.0.0.1:0").expect("bind front");
        let back = UdpSocket::bind("127.0.0.1:0").expect("bind back");
        for s in [&front, &back] {
            s.set_read_timeout(Some(Duration::from_millis(2)))
                .expect("timeout");
        }
        let front_addr = front.local_addr().expect("addr");
        let shared = Arc::new(RelayShared::default());
        let (front2, back2) = (
            front.try_clone().expect("clone"),
            back.try_clone().expect("clone"),
        );
        let s1 = Arc::clone(&shared);
        let commands = std::thread::Builder::new()
            .name("relay-cmds".into())
            .spawn(move || {
                let mut buf = [0u8; 2048];
                let mut last_replay = Instant::now();
                while !s1.stop.load(Ordering::Relaxed) {
                    let mode = s1.mode.load(Ordering::Relaxed);
                    if mode == REPLAY_FROM_ROBOT_PORT
                        && last_replay.elapsed() >= Duration::from_millis(2)
                    {
                        last_replay = Instant::now();
                        let state = lock(&s1.last_state).clone();
                        let to = *lock(&s1.server);
                        if let (Some(state), Some(to)) = (state, to) {
                            let _ = front.send_to(&state, to);
                        }
                    }
                    let Ok((len, from)) = front.recv_from(&mut buf) else {
                        continue;
                    };
                    *lock(&s1.server) = Some(from);
                    if let Ok(cmd) = HighCmd::decode(&buf[..len]) {
                        lock(&s1.cmds).push((Instant::now(), cmd));
                    }
                    if mode == FORWARD {
                        let _ = back.send_to(&buf[..len], robot);
                    }
                }
            })
            .expect("relay thread");
        let s2 = Arc::clone(&shared);
        let states = std::thread::Builder::new()
            .name("relay-states".into())
            .spawn(move || {
                let mut buf = [0u8; 2048];
                while !s2.stop.load(Ordering::Relaxed) {
                    let Ok((len, _)) = back2.recv_from(&mut buf) else {
                        continue;
                    };
                    let to = *lock(&s2.server);
                    if s2.mode.load(Ordering::Relaxed) != FORWARD {
                        continue;
                    }
                    if let Some(to) = to {
                        let _ = front2.send_to(&buf[..len], to);
                        if len == HIGH_STATE_LEN {
                            *lock(&s2.last_state) = Some(buf[..len].to_vec());
                        }
                    }
                }
            })
            .expect("relay thread");
        Self {
            front_addr,
            shared,
            threads: vec![commands, states],
        }
    }

    fn set_mode(&self, mode: u8) {
        self.shared.mode.store(mode, Ordering::Relaxed);
    }

    fn last_state(&self) -> Vec<u8> {
        lock(&self.shared.last_state)
            .clone()
            .expect("a HighState was relayed")
    }

    /// Commands received at or after `since`.
    fn cmds_since(&self, since: Instant) -> Vec<HighCmd> {
        lock(&self.shared.cmds)
            .iter()
            .filter(|(at, _)| *at >= since)
            .map(|(_, c)| *c)
            .collect()
    }
}

impl Drop for Relay {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

fn moving(cmd: &HighCmd) -> bool {
    cmd.mode == Mode::WALK && (cmd.velocity_m_per_s != [0.0; 2] || cmd.yaw_speed_rad_per_s != 0.0)
}

/// The server's local UDP port, from `hardware.robot.local_addr`.
async fn server_udp(served: &Served) -> SocketAddr {
    let (_, state) = served.api("GET", "/api/state", None).await;
    let local: SocketAddr = state["hardware"]["robot"]["local_addr"]
        .as_str()
        .expect("local_addr")
        .parse()
        .expect("an address");
    SocketAddr::from(([127, 0, 0, 1], local.port()))
}

/// Runs the go1 backend walking on a 10 N pull through the relay, kills the
/// robot, and lets `replay` send the recorded state until the link is
/// judged. Returns the server's state once the link went stale, with the
/// commands the server sent from 50 ms after the stale tick on.
#[allow(clippy::await_holding_lock)] // the rig guard serialises whole tests
async fn dead_robot_replayed(
    replay: impl FnOnce(&Relay, Vec<u8>, SocketAddr) -> Replayer,
) -> Value {
    let _exclusive = exclusive();
    let robot = FakeGo1Peer::spawn(FakeGo1Config::default(), None).expect("fake robot");
    let relay = Relay::start(robot.local_addr());
    let cup = FakeMighty::start(FakeMightyConfig {
        initial: CupInput {
            pull_n: 10.0,
            ..CupInput::default()
        },
        ..FakeMightyConfig::default()
    })
    .expect("fake cup");
    let served = Served::spawn(&mut serve_go1(
        &relay.front_addr.to_string(),
        cup.slave_path(),
        &[],
    ));
    let (mut ws, _) = served.telemetry("").await;
    start_running(&served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "running" && f(&r["v"][0]) > 0.2
    })
    .await;
    let to = server_udp(&served).await;

    // The robot dies; the recorded bytes keep coming.
    relay.set_mode(DEAD);
    drop(robot);
    let recorded = relay.last_state();
    let replayer = replay(&relay, recorded, to);
    let records = records_until(&mut ws, Duration::from_secs(2), |r| r["robot_link"] != "ok").await;
    let stale = records.last().expect("record").clone();
    let judged_at = Instant::now();
    assert!(
        v_of(&stale) == [0.0; 3],
        "the stale tick commands zero: {stale}"
    );
    assert_eq!(stale["fault"], "robot_link_down", "{stale}");
    assert_eq!(stale["control"], "idle", "{stale}");
    // The records began at the robot's death (or a little before, if the
    // socket lagged): the stop came within the 100 ms limit, plus a few
    // ticks and the machine's scheduling.
    let first = records.first().expect("records");
    let late_s = f(&stale["t"]) - f(&first["t"]);
    assert!(late_s < 0.4, "stale {late_s} s after the robot died");
    // The replay goes on: the link stays down and nothing moves the robot.
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_ne!(state["links"]["robot"], "ok", "{state}");
    assert_ne!(state["control"], "running", "{state}");
    let after = relay.cmds_since(judged_at + Duration::from_millis(50));
    assert!(
        after.len() > 50,
        "the server keeps sending: {}",
        after.len()
    );
    assert!(
        after.iter().all(|c| !moving(c)),
        "a moving command after the stale link"
    );
    drop(replayer);
    state
}

/// A thread that sends the recorded state every 2 ms until dropped.
struct Replayer {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Replayer {
    fn from_socket(socket: UdpSocket, state: Vec<u8>, to: SocketAddr) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::Builder::new()
            .name("replayer".into())
            .spawn(move || {
                while !flag.load(Ordering::Relaxed) {
                    let _ = socket.send_to(&state, to);
                    std::thread::sleep(Duration::from_millis(2));
                }
            })
            .expect("replayer");
        Self {
            stop,
            thread: Some(thread),
        }
    }

    fn none() -> Self {
        Self {
            stop: Arc::new(AtomicBool::new(true)),
            thread: None,
        }
    }
}

impl Drop for Replayer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// The rig guard serialises whole tests, each on its own runtime.
#[allow(clippy::await_holding_lock)]
async fn a_replayed_high_state_from_another_port_does_not_keep_a_dead_robot_alive() {
    let state = dead_robot_replayed(|_, recorded, to| {
        // Same IP as the robot (loopback), another port.
        let impostor = UdpSocket::bind("127.0.0.1:0").expect("bind");
        Replayer::from_socket(impostor, recorded, to)
    })
    .await;
    let robot = &state["hardware"]["robot"];
    assert!(f(&robot["foreign"]) > 50.0, "counted as foreign: {robot}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[allow(clippy::await_holding_lock)]
async fn a_replayed_high_state_from_the_robots_own_port_is_not_fresh() {
    let state = dead_robot_replayed(|relay, _, _| {
        relay.set_mode(REPLAY_FROM_ROBOT_PORT);
        Replayer::none()
    })
    .await;
    let robot = &state["hardware"]["robot"];
    assert!(f(&robot["repeated"]) > 50.0, "counted as repeated: {robot}");
}

/// Runs a stand-in with `args`; it must refuse them with a clap error (exit
/// 2) naming `flag`, quickly, and without a panic.
fn refused(args: &[&str], flag: &str) {
    let start = Instant::now();
    let out = run(tandem().args(args));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{args:?} took {:?}",
        start.elapsed()
    );
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(stderr.contains(flag), "{args:?} names {flag}: {stderr}");
}

#[test]
fn stand_in_flags_out_of_range_are_clap_errors_not_panics() {
    for rate in ["1e-300", "0", "-1", "1e300", "NaN", "inf", "5000"] {
        let flag = format!("--rate-hz={rate}");
        refused(&["fake-mighty", "--pty", &flag], "--rate-hz");
    }
    refused(
        &["fake-mighty", "--pty", "--duration-s=inf"],
        "--duration-s",
    );
    refused(&["fake-mighty", "--pty", "--pull-n=NaN"], "--pull-n");
    refused(&["fake-mighty", "--pty", "--noise=-1"], "--noise");
    for bad in ["NaN", "-1", "1e300"] {
        for name in ["--time-constant-s", "--silence-timeout-s"] {
            let flag = format!("{name}={bad}");
            refused(&["fake-go1", "--listen", "127.0.0.1:0", &flag], name);
        }
    }
}

#[test]
fn bench_udp_refuses_an_absurd_rate_or_length_without_a_panic() {
    // The same class as fake-mighty's: 1/rate was made a Duration unchecked.
    for (args, flag) in [
        (["--rate-hz=1e-300", "--seconds=1"], "--rate-hz"),
        (["--rate-hz=1e300", "--seconds=1"], "--rate-hz"),
        (["--rate-hz=500", "--seconds=1e300"], "--seconds"),
    ] {
        let start = Instant::now();
        let out = run(tandem().args(["bench", "udp"]).args(args));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(start.elapsed() < Duration::from_secs(5), "{args:?}");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        assert!(!out.status.success(), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?} names {flag}: {stderr}");
    }
}

#[test]
fn fake_mighty_with_a_duration_beyond_the_clock_runs_instead_of_panicking() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = tandem()
        .args(["fake-mighty", "--pty", "--duration-s", "1e300"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("fake-mighty");
    let mut line = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut line)
        .expect("line");
    assert!(line.starts_with("/dev/pts/"), "{line}");
    std::thread::sleep(Duration::from_millis(300));
    let exited = child.try_wait().expect("try_wait");
    let _ = child.kill();
    let out = child.wait_with_output().expect("wait");
    assert!(
        exited.is_none(),
        "exited ({exited:?}): {}",
        String::from_utf8_lossy(&out.stderr)
    );
}
