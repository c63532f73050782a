//! The hardware rig: the real `tandem serve --backend go1` against the
//! stand-in robot (`FakeGo1Peer`, loopback UDP) and the stand-in cup
//! (`FakeMighty`, a real pty), plus HTTP and telemetry helpers.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use serde_json::Value;
use tandem_core::go1::Mode;
use tandem_server::links::fake_go1::{FakeGo1Config, FakeGo1Peer, ReceivedCmd};
use tandem_server::links::fake_mighty::{FakeMighty, FakeMightyConfig};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;

use crate::support::tandem;

pub const TOKEN: &str = "hw-e2e-token-0123456789";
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
    child: Child,
    pub addr: String,
    _exclusive: std::sync::MutexGuard<'static, ()>,
}

/// Waits for the one URL line and returns `host:port`.
pub fn url_addr(child: &mut Child) -> String {
    let stdout = child.stdout.take().expect("stdout");
    let (tx, rx) = std::sync::mpsc::sync_channel(1);
    std::thread::Builder::new()
        .name("hw-e2e-stdout".into())
        .spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        })
        .expect("reader thread");
    let line = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("the URL line within 20 s");
    line.trim()
        .strip_prefix("Tandem dashboard: http://")
        .and_then(|rest| rest.split('/').next())
        .unwrap_or_else(|| panic!("URL line: {line:?}"))
        .to_owned()
}

/// `tandem serve --backend go1` for this robot and sensor path.
pub fn serve_go1(robot: &str, sensor: &std::path::Path, extra: &[&str]) -> Command {
    let mut cmd = tandem();
    cmd.args(["serve", "--backend", "go1", "--robot", robot])
        .args(["--local-port", "0", "--sensor"])
        .arg(sensor)
        .args(["--listen", "127.0.0.1:0", "--token", TOKEN])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    cmd
}

impl Rig {
    pub fn start(robot: FakeGo1Config, cup: FakeMightyConfig) -> Self {
        let exclusive = exclusive();
        let robot = FakeGo1Peer::spawn(robot, None).expect("fake robot");
        let cup = FakeMighty::start(cup).expect("fake cup");
        let mut child = serve_go1(&robot.local_addr().to_string(), cup.slave_path(), &[])
            .spawn()
            .expect("spawn tandem serve");
        let addr = url_addr(&mut child);
        Self {
            robot,
            cup,
            child,
            addr,
            _exclusive: exclusive,
        }
    }

    pub async fn api(&self, method: &str, path: &str, body: Option<Value>) -> (u16, String) {
        http(&self.addr, method, path, body).await
    }

    pub async fn api_json(&self, method: &str, path: &str, body: Option<Value>) -> (u16, Value) {
        let (status, text) = self.api(method, path, body).await;
        (status, serde_json::from_str(&text).unwrap_or(Value::Null))
    }

    pub async fn telemetry(&self) -> Ws {
        let url = format!("ws://{}/ws/telemetry?token={TOKEN}", self.addr);
        let (mut ws, _) = tokio_tungstenite::connect_async(url)
            .await
            .expect("ws connect");
        let hello = next_json(&mut ws).await.expect("hello");
        assert_eq!(hello["type"], "hello");
        assert_eq!(hello["backend"], "go1");
        ws
    }

    pub fn sigterm(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(status.success());
    }

    pub fn wait_exit(&mut self, within: Duration) -> Option<std::process::ExitStatus> {
        let start = Instant::now();
        while start.elapsed() < within {
            if let Some(s) = self.child.try_wait().expect("try_wait") {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        None
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One HTTP/1.1 request: (status, body text).
pub async fn http(addr: &str, method: &str, path: &str, body: Option<Value>) -> (u16, String) {
    let mut stream = tokio::net::TcpStream::connect(addr).await.expect("connect");
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nAuthorization: Bearer {TOKEN}\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    stream.write_all(req.as_bytes()).await.expect("write");
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).await.expect("read");
    let text = String::from_utf8_lossy(&raw).into_owned();
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("status line: {text}"));
    let (head, payload) = text.split_once("\r\n\r\n").unwrap_or((&text, ""));
    let payload = if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        dechunk(payload)
    } else {
        payload.to_owned()
    };
    (status, payload)
}

fn dechunk(mut s: &str) -> String {
    let mut out = String::new();
    while let Some((size, rest)) = s.split_once("\r\n") {
        let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
        if n == 0 || rest.len() < n {
            break;
        }
        out.push_str(&rest[..n]);
        s = rest[n..].trim_start_matches("\r\n");
    }
    out
}

pub type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

async fn next_json(ws: &mut Ws) -> Option<Value> {
    loop {
        match tokio::time::timeout(Duration::from_secs(5), ws.next())
            .await
            .ok()??
        {
            Ok(Message::Text(t)) => return serde_json::from_str(t.as_str()).ok(),
            Ok(Message::Close(_)) | Err(_) => return None,
            Ok(_) => {}
        }
    }
}

/// Reads telemetry until `pred` holds for a record (panics after
/// `within`); returns every record read.
pub async fn records_until(
    ws: &mut Ws,
    within: Duration,
    mut pred: impl FnMut(&Value) -> bool,
) -> Vec<Value> {
    let start = Instant::now();
    let mut seen = Vec::new();
    while start.elapsed() < within {
        let Some(msg) = next_json(ws).await else {
            break;
        };
        for r in msg["records"].as_array().into_iter().flatten() {
            seen.push(r.clone());
            if pred(r) {
                return seen;
            }
        }
    }
    panic!(
        "condition not met within {within:?}; last record {:?}",
        seen.last()
    );
}

/// Reads telemetry for `duration`.
pub async fn records_for(ws: &mut Ws, duration: Duration) -> Vec<Value> {
    let end = Instant::now() + duration;
    let mut seen = Vec::new();
    while Instant::now() < end {
        let Some(msg) = next_json(ws).await else {
            break;
        };
        seen.extend(msg["records"].as_array().into_iter().flatten().cloned());
    }
    seen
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

/// Waits until both links report ok, then starts the controller and checks
/// it stays running. On a machine busy enough to starve the stand-ins for
/// 100 ms a link fault halts it at once (as it must); then this waits for
/// the links and starts again, a few times.
pub async fn start_running(rig: &Rig) {
    start_running_at(&rig.addr).await;
}

/// [`start_running`] for a server at `addr`.
pub async fn start_running_at(addr: &str) {
    let state = |addr: &str| {
        let addr = addr.to_owned();
        async move {
            let (_, text) = http(&addr, "GET", "/api/state", None).await;
            serde_json::from_str::<Value>(&text).unwrap_or(Value::Null)
        }
    };
    for _ in 0..5 {
        let start = Instant::now();
        loop {
            let s = state(addr).await;
            // Before the first tick the board shows defaults: wait for a
            // sample and a HighState as well.
            let seen = s["hardware"]["sensor"]["sample_seq"].as_u64() > Some(0)
                && s["hardware"]["robot"]["good"].as_u64() > Some(0);
            if seen && s["links"]["robot"] == "ok" && s["links"]["sensor"] == "ok" {
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "links not ok: {s}"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        let (status, body) = http(addr, "POST", "/api/control/start", None).await;
        assert_eq!(status, 200, "start: {body}");
        tokio::time::sleep(Duration::from_millis(50)).await;
        let s = state(addr).await;
        if s["control"] == "running" {
            return;
        }
        eprintln!("start_running: halted by a link fault right after start, retrying: {s}");
    }
    panic!("the controller does not stay running");
}
