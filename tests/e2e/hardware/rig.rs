//! The hardware rig: the real `tandem serve --backend go1` against the
//! stand-in robot (`FakeGo1Peer`, loopback UDP) and the stand-in cup
//! (`FakeMighty`, a real pty), plus helpers to read what the robot got.

use std::process::Command;
use std::time::Duration;

use serde_json::Value;
use tandem_core::go1::Mode;
use tandem_standins::fake_go1::{FakeGo1Config, FakeGo1Peer, ReceivedCmd};
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};

use crate::support::served::{Served, serve_command};
pub use crate::support::ws::{Ws, records_for, records_until};

pub const DT: f64 = 0.002;

/// One hardware rig at a time: each runs a server, a robot and a cup, and
/// the timing checks (3 ticks of 2 ms) need the 2-core machine's attention.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Holds the rig lock (a failed test must not block the others).
pub fn exclusive() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A running server with its two stand-ins; the server is killed on drop.
pub struct Rig {
    pub robot: FakeGo1Peer,
    pub cup: FakeMighty,
    pub served: Served,
    _exclusive: std::sync::MutexGuard<'static, ()>,
}

/// `tandem serve --backend go1` for this robot and sensor path.
pub fn serve_go1(robot: &str, sensor: &std::path::Path, extra: &[&str]) -> Command {
    let mut cmd = serve_command("127.0.0.1:0");
    cmd.args(["--backend", "go1", "--robot", robot])
        .args(["--local-port", "0", "--sensor"])
        .arg(sensor)
        .args(extra);
    cmd
}

impl Rig {
    pub fn start(robot: FakeGo1Config, cup: FakeMightyConfig) -> Self {
        Self::start_with(robot, cup, &[])
    }

    /// [`Rig::start`] with more `tandem serve` flags.
    pub fn start_with(robot: FakeGo1Config, cup: FakeMightyConfig, extra: &[&str]) -> Self {
        let exclusive = exclusive();
        let robot = FakeGo1Peer::spawn(robot, None).expect("fake robot");
        let cup = FakeMighty::start(cup).expect("fake cup");
        let served = Served::spawn(&mut serve_go1(
            &robot.local_addr().to_string(),
            cup.slave_path(),
            extra,
        ));
        Self {
            robot,
            cup,
            served,
            _exclusive: exclusive,
        }
    }

    /// Telemetry, checked to come from the go1 backend.
    pub async fn telemetry(&self) -> Ws {
        let (ws, hello) = self.served.telemetry("").await;
        assert_eq!(hello["backend"], "go1");
        ws
    }
}

pub fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

pub fn v_of(record: &Value) -> [f64; 3] {
    std::array::from_fn(|i| f(&record["v"][i]))
}

/// A HighCmd's velocity triple, or `None` if it is not a walk command.
pub fn walk_velocity(r: &ReceivedCmd) -> Option<[f32; 3]> {
    (r.cmd.mode == Mode::WALK).then(|| {
        let [vx, vy] = r.cmd.velocity_m_per_s;
        [vx, vy, r.cmd.yaw_speed_rad_per_s]
    })
}

/// Whether a command moves the robot.
pub fn moving(r: &ReceivedCmd) -> bool {
    walk_velocity(r).is_some_and(|v| v.iter().any(|x| *x != 0.0))
}

/// Runs the server's pre-flight and overrides whatever the stand-ins
/// fail (a test rig is not a lab); the gate's last answer.
pub async fn waive_preflight(served: &Served) -> Value {
    let (status, reply) = served.api("GET", "/api/preflight", None).await;
    assert_eq!(status, 200, "{reply}");
    // Each override answers the gate without running the pre-flight again.
    let mut last = reply.clone();
    for c in reply["report"]["checks"].as_array().expect("checks") {
        if c["ok"] == false {
            let body = waive(c["name"].as_str().expect("name"));
            let (status, body) = served
                .api("POST", "/api/preflight/override", Some(body))
                .await;
            assert_eq!(status, 200, "{body}");
            last = body;
        }
    }
    last
}

fn waive(check: &str) -> Value {
    serde_json::json!({"check": check, "reason": "stand-in rig in a test"})
}

/// [`waive_preflight`], and waives the sign check too (nobody is at the
/// object to push it), so a live Start is allowed.
pub async fn clear_preflight(served: &Served) {
    let last = waive_preflight(served).await;
    if last["start_allowed"] != true {
        let (status, body) = served
            .api("POST", "/api/preflight/override", Some(waive("sign_check")))
            .await;
        assert_eq!(status, 200, "{body}");
        assert_eq!(body["start_allowed"], true, "{body:#}");
    }
}

/// Whether `state` shows both links ok with a sample and a HighState
/// taken (a Go1's HighState, a Go2's state, a ROS 2 base's odometry):
/// before the first tick the
/// board shows defaults.
pub fn links_ready(state: &Value) -> bool {
    state["links"]["robot"] == "ok"
        && state["links"]["sensor"] == "ok"
        && state["hardware"]["sensor"]["sample_seq"].as_u64() > Some(0)
        && (state["hardware"]["robot"]["good"].as_u64() > Some(0)
            || state["hardware"]["go2"]["states"].as_u64() > Some(0)
            || state["hardware"]["base"]["states"].as_u64() > Some(0))
}

/// Waits (10 s at most) until [`links_ready`].
pub async fn links_up(served: &Served) {
    served
        .state_until(Duration::from_secs(10), links_ready)
        .await;
}

/// Waits until both links report ok, then starts the controller and checks
/// it stays running. On a machine busy enough to starve the stand-ins for
/// 100 ms a link fault halts it at once (as it must); then this waits for
/// the links and starts again, a few times.
/// The go1 backend holds the first Start on the pre-flight: cleared
/// here once ([`clear_preflight`]).
pub async fn start_running(served: &Served) {
    for _ in 0..5 {
        links_up(served).await;
        let (status, body) = served.api_text("POST", "/api/control/start", None).await;
        if status == 409 && body.contains("pre-flight") {
            // Once per server: the go1 backend holds Start on it.
            clear_preflight(served).await;
            continue;
        }
        assert_eq!(status, 200, "start: {body}");
        tokio::time::sleep(Duration::from_millis(50)).await;
        let (_, s) = served.api("GET", "/api/state", None).await;
        if s["control"] == "running" {
            return;
        }
        eprintln!("start_running: halted by a link fault right after start, retrying: {s}");
    }
    panic!("the controller does not stay running");
}
