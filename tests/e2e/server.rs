//! `tandem serve` end to end: the real binary on a free port, its REST API
//! over plain HTTP/1.1 and its telemetry over a WebSocket
//! (tokio-tungstenite).

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use serde_json::{Value, json};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;

use crate::support::{Scratch, tandem};

const TOKEN: &str = "e2e-token-0123456789";
const DT: f64 = 0.002;

/// A running `tandem serve` on 127.0.0.1:0, killed on drop.
struct Served {
    child: Child,
    addr: String,
}

impl Served {
    fn start() -> Self {
        Self::start_with(&mut tandem())
    }

    fn start_with(cmd: &mut Command) -> Self {
        let mut child = cmd
            .args(["serve", "--listen", "127.0.0.1:0", "--token", TOKEN])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn tandem serve");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        std::thread::Builder::new()
            .name("e2e-stdout".into())
            .spawn(move || {
                let mut line = String::new();
                let _ = BufReader::new(stdout).read_line(&mut line);
                let _ = tx.send(line);
            })
            .expect("reader thread");
        let line = rx
            .recv_timeout(Duration::from_secs(20))
            .expect("the URL line within 20 s");
        let url = line
            .trim()
            .strip_prefix("Tandem dashboard: ")
            .unwrap_or_else(|| panic!("URL line: {line:?}"));
        assert!(url.ends_with(&format!("/?token={TOKEN}")), "{url}");
        let addr = url
            .trim_start_matches("http://")
            .split('/')
            .next()
            .expect("host:port")
            .to_owned();
        Self { child, addr }
    }

    fn ws_url(&self, query: &str) -> String {
        format!("ws://{}/ws/telemetry?token={TOKEN}{query}", self.addr)
    }

    async fn http(
        &self,
        method: &str,
        path: &str,
        token: Option<&str>,
        body: Option<Value>,
    ) -> (u16, Value) {
        http(&self.addr, method, path, token, body).await
    }

    async fn api(&self, method: &str, path: &str, body: Option<Value>) -> (u16, Value) {
        http(&self.addr, method, path, Some(TOKEN), body).await
    }

    fn sigterm(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(status.success());
    }

    fn wait_exit(&mut self, within: Duration) -> Option<std::process::ExitStatus> {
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

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// One HTTP/1.1 request; (status, JSON body or Null).
async fn http(
    addr: &str,
    method: &str,
    path: &str,
    token: Option<&str>,
    body: Option<Value>,
) -> (u16, Value) {
    let mut stream = tokio::net::TcpStream::connect(addr).await.expect("connect");
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let auth = token
        .map(|t| format!("Authorization: Bearer {t}\r\n"))
        .unwrap_or_default();
    let req = format!(
        "{method} {path} HTTP/1.1\r\nHost: {}\r\n{auth}Content-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        addr,
        body.len()
    );
    stream.write_all(req.as_bytes()).await.expect("write");
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).await.expect("read");
    let text = String::from_utf8_lossy(&raw);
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
    (
        status,
        serde_json::from_str(&payload).unwrap_or(Value::Null),
    )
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

type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Connects and returns the socket after checking the hello.
async fn telemetry(served: &Served, query: &str) -> (Ws, Value) {
    let (mut ws, _) = tokio_tungstenite::connect_async(served.ws_url(query))
        .await
        .expect("ws connect");
    let hello = next_json(&mut ws).await.expect("hello");
    assert_eq!(hello["type"], "hello", "{hello}");
    (ws, hello)
}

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

/// Reads records until `pred` holds for one; returns every record read.
async fn records_until(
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

/// Keeps the operator's hand on the object (the sim zeroes it after 200 ms).
fn keep_pulling(served: &Served, fx: f64) -> tokio::task::JoinHandle<()> {
    let addr = served.addr.clone();
    tokio::spawn(async move {
        loop {
            http(
                &addr,
                "POST",
                "/api/sim/hand",
                Some(TOKEN),
                Some(json!({"fx": fx})),
            )
            .await;
            tokio::time::sleep(Duration::from_millis(40)).await;
        }
    })
}

fn t_of(r: &Value) -> f64 {
    r["t"].as_f64().expect("t")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn token_required_401_without() {
    let served = Served::start();
    assert_eq!(served.http("GET", "/api/health", None, None).await.0, 200);
    let (status, body) = served.http("GET", "/api/state", None, None).await;
    assert_eq!(status, 401);
    assert!(body["error"].is_string());
    assert_eq!(
        served
            .http("GET", "/api/state", Some("wrong-token-xyz"), None)
            .await
            .0,
        401
    );
    assert_eq!(
        served
            .http("POST", "/api/control/start", None, None)
            .await
            .0,
        401
    );
    let (status, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(status, 200);
    assert_eq!(
        state["control"], "idle",
        "the unauthorised start changed nothing"
    );
    assert_eq!(
        served
            .http("GET", &format!("/api/state?token={TOKEN}"), None, None)
            .await
            .0,
        200
    );
    let bad_ws = tokio_tungstenite::connect_async(format!(
        "ws://{}/ws/telemetry?token=nope-nope",
        served.addr
    ))
    .await;
    assert!(bad_ws.is_err(), "the WebSocket needs the token too");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn patch_then_get_round_trip_and_invalid_patch_changes_nothing() {
    let served = Served::start();
    let (status, body) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"zeta_low": 0.3, "bap": false, "damping_mode": "low"})),
        )
        .await;
    assert_eq!(status, 200, "{body}");
    let (_, params) = served.api("GET", "/api/params", None).await;
    assert_eq!(params["zeta_low"], 0.3);
    assert_eq!(params["bap"], false);
    assert_eq!(params["damping_mode"], "low");
    assert_eq!(
        params["mass_xy"], 13.0,
        "untouched fields keep their values"
    );

    let (status, err) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"zeta_low": 0.5, "mass_xy": 0.0})),
        )
        .await;
    assert_eq!(status, 422, "{err}");
    assert_eq!(err["field"], "mass_xy");
    assert_eq!(err["rule"], "must be finite and > 0");
    let (status, err) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"zeta_low": 0.5, "mass": 1.0})),
        )
        .await;
    assert_eq!(status, 400, "{err}");
    assert_eq!(err["field"], "mass");
    let (_, after) = served.api("GET", "/api/params", None).await;
    assert_eq!(after, params, "nothing applied");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn telemetry_delivers_every_tick_on_the_2ms_grid() {
    let served = Served::start();
    let (mut ws, hello) = telemetry(&served, "").await;
    assert_eq!(hello["schema_version"], 1);
    assert_eq!(hello["backend"], "sim");
    assert_eq!(hello["params"]["f_min"], -48.0);
    let start = Instant::now();
    let mut ts = Vec::new();
    while start.elapsed() < Duration::from_secs(3) {
        let msg = next_json(&mut ws).await.expect("message");
        if msg["type"] == "telemetry" {
            let records = msg["records"].as_array().expect("records");
            assert!(
                !records.is_empty() && records.len() <= 10,
                "≤ 20 ms of ticks per message"
            );
            let first = &records[0];
            for key in [
                "v",
                "u_h",
                "f",
                "f_m",
                "W",
                "dW_dfm",
                "F_v",
                "zeta",
                "power",
                "energy",
                "pose",
                "detached",
                "barrier_violated",
                "control",
                "robot_link",
                "sensor_link",
            ] {
                assert!(first.get(key).is_some(), "record lacks {key}: {first}");
            }
            ts.extend(records.iter().map(t_of));
        }
    }
    let span = ts.last().expect("records") - ts[0];
    assert!(span > 2.8, "records cover the 3 s: {span}");
    let expected = (span / DT).round() + 1.0;
    let ratio = ts.len() as f64 / expected;
    assert!(ratio >= 0.98, "delivered {} of {expected} ticks", ts.len());
    let mut exact = 0;
    for w in ts.windows(2) {
        let gap = (w[1] - w[0]) / DT;
        assert!(w[1] > w[0], "t strictly increasing: {} then {}", w[0], w[1]);
        assert!(
            (gap - gap.round()).abs() < 1e-6,
            "t on the 2 ms grid: {} then {}",
            w[0],
            w[1]
        );
        exact += usize::from((gap - 1.0).abs() < 1e-6);
    }
    assert!(exact as f64 >= 0.98 * (ts.len() - 1) as f64, "spaced 2 ms");
    // Decimation.
    let (mut slow, hello) = telemetry(&served, "&rate=50").await;
    assert_eq!(hello["decimate_every"], 10);
    let msg = next_json(&mut slow).await.expect("message");
    for r in msg["records"].as_array().expect("records") {
        assert_eq!(r["seq"].as_u64().expect("seq") % 10, 0);
    }
}

/// Sends the PATCH when the client has just seen grid time T and returns
/// how far past T (s) the first record carrying the change lies.
async fn patch_delay(
    served: &Served,
    ws: &mut Ws,
    patch: Value,
    shows: impl Fn(&Value) -> bool,
) -> f64 {
    // Catch up: read until nothing more is waiting, so t_seen is current.
    let mut t_seen = t_of(
        records_until(ws, Duration::from_secs(5), |_| true)
            .await
            .last()
            .expect("a record"),
    );
    while let Ok(Some(Ok(Message::Text(text)))) =
        tokio::time::timeout(Duration::from_millis(1), ws.next()).await
    {
        let msg: Value = serde_json::from_str(text.as_str()).expect("json");
        if let Some(last) = msg["records"].as_array().and_then(|r| r.last()) {
            t_seen = t_of(last);
        }
    }
    let (status, body) = served.api("PATCH", "/api/params", Some(patch)).await;
    assert_eq!(status, 200, "{body}");
    let after = records_until(ws, Duration::from_secs(5), shows).await;
    t_of(after.last().expect("the change")) - t_seen
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn patch_of_bap_or_damping_mode_is_in_telemetry_within_20ms() {
    let served = Served::start();
    let (mut ws, _) = telemetry(&served, "").await;
    let d_bap = patch_delay(&served, &mut ws, json!({"bap": false}), |r| {
        r["bap"] == false
    })
    .await;
    let d_mode = patch_delay(&served, &mut ws, json!({"damping_mode": "high"}), |r| {
        r["damping_mode"] == "high"
    })
    .await;
    let d_back = patch_delay(&served, &mut ws, json!({"bap": true}), |r| r["bap"] == true).await;
    for (what, d) in [
        ("bap off", d_bap),
        ("damping high", d_mode),
        ("bap on", d_back),
    ] {
        assert!(
            d <= 0.020 + 1e-9,
            "{what}: visible {:.1} ms after the tick seen before the PATCH",
            d * 1e3
        );
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn estop_gives_zero_velocity_in_the_very_next_record() {
    let served = Served::start();
    let (mut ws, _) = telemetry(&served, "").await;
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!((status, body["control"].clone()), (200, json!("running")));
    let pull = keep_pulling(&served, 30.0);
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["v"][0].as_f64().is_some_and(|v| v > 0.05)
    })
    .await;
    let (status, body) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!((status, body["control"].clone()), (200, json!("estopped")));
    let records = records_until(&mut ws, Duration::from_secs(5), |r| {
        r["control"] == "estopped"
    })
    .await;
    let stopped = records.last().expect("the e-stop record");
    assert_eq!(stopped["v"], json!([0.0, 0.0, 0.0]), "{stopped}");
    if let Some(before) = records.iter().rev().nth(1) {
        assert_eq!(before["control"], "running");
        assert!(
            before["v"][0].as_f64().expect("v") > 0.0,
            "moving right before: {before}"
        );
        assert!(
            (t_of(stopped) - t_of(before) - DT).abs() < 1e-9,
            "consecutive ticks"
        );
    }
    let later = records_until(&mut ws, Duration::from_secs(2), |r| {
        t_of(r) > t_of(stopped) + 0.1
    })
    .await;
    assert!(
        later
            .iter()
            .all(|r| r["v"] == json!([0.0, 0.0, 0.0]) && r["control"] == "estopped"),
        "latched"
    );
    let (status, _) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "start is refused until reset");
    pull.abort();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_commands_zero_for_10_ticks_then_exits_0() {
    let mut served = Served::start();
    let (mut ws, _) = telemetry(&served, "").await;
    served.api("POST", "/api/control/start", None).await;
    let pull = keep_pulling(&served, 30.0);
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["v"][0].as_f64().is_some_and(|v| v > 0.05)
    })
    .await;
    pull.abort();
    served.sigterm();
    let mut tail = Vec::new();
    while let Some(msg) = next_json(&mut ws).await {
        tail.extend(msg["records"].as_array().into_iter().flatten().cloned());
    }
    let status = served
        .wait_exit(Duration::from_secs(5))
        .expect("exits within 5 s");
    assert!(status.success(), "exit status {status:?}");
    let zeros = tail
        .iter()
        .rev()
        .take_while(|r| r["v"] == json!([0.0, 0.0, 0.0]))
        .count();
    assert!(
        zeros >= 10,
        "at least 10 zero-velocity ticks at the end, got {zeros}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_panic_commands_zero_before_the_process_dies() {
    let mut served = Served::start_with(tandem().env("TANDEM_TEST_PANIC_AFTER_MS", "1500"));
    let (mut ws, _) = telemetry(&served, "").await;
    served.api("POST", "/api/control/start", None).await;
    let pull = keep_pulling(&served, 30.0);
    records_until(&mut ws, Duration::from_secs(5), |r| {
        r["v"][0].as_f64().is_some_and(|v| v > 0.05)
    })
    .await;
    let mut tail = Vec::new();
    while let Some(msg) = next_json(&mut ws).await {
        tail.extend(msg["records"].as_array().into_iter().flatten().cloned());
    }
    pull.abort();
    let status = served
        .wait_exit(Duration::from_secs(5))
        .expect("dies within 5 s");
    assert_eq!(status.code(), Some(101), "{status:?}");
    assert!(
        tail.iter()
            .any(|r| r["v"][0].as_f64().is_some_and(|v| v > 0.05)),
        "it was moving"
    );
    let zeros = tail
        .iter()
        .rev()
        .take_while(|r| r["v"] == json!([0.0, 0.0, 0.0]))
        .count();
    assert!(
        zeros >= 10,
        "zero velocity before death, got {zeros} zero ticks at the end"
    );
}

#[test]
fn unknown_config_key_is_an_error_naming_it() {
    let scratch = Scratch::new("serve-config");
    let path = scratch.path("bad.toml");
    std::fs::write(&path, "[control]\nperiod_us = 2000\nspeed = 3\n").expect("write");
    let out = tandem()
        .args(["serve", "--listen", "127.0.0.1:0", "--config"])
        .arg(&path)
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("speed"), "{err}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_scripted_scenario_leads_the_robot() {
    let served = Served::start();
    let (mut ws, _) = telemetry(&served, "&rate=50").await;
    let (status, body) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "translate", "start_delay_s": 0.0, "move_time_s": 2.0})),
        )
        .await;
    assert_eq!(
        (status, body["person"].clone()),
        (200, json!("translate")),
        "{body}"
    );
    assert_eq!(served.api("POST", "/api/control/start", None).await.0, 200);
    let seen = records_until(&mut ws, Duration::from_secs(5), |r| {
        r["robot_pose"][0].as_f64().is_some_and(|x| x > 0.2)
    })
    .await;
    assert!(seen.iter().all(|r| r["detached"] == false));
    let (status, err) = served
        .api(
            "POST",
            "/api/sim/scenario",
            Some(json!({"scenario": "arc", "move_time_s": -1.0})),
        )
        .await;
    assert_eq!((status, err["field"].clone()), (422, json!("move_time_s")));
}
