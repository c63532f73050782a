//! `tandem serve` end to end: the real binary on a free port, its REST API
//! over plain HTTP/1.1 and its telemetry over a WebSocket
//! (tokio-tungstenite). This file holds the harness; the tests are in the
//! submodules.

mod api;
mod experiments;
mod recordings;
mod safety;
mod telemetry;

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

    /// `tandem serve` with extra flags after the harness's own.
    fn start_args(extra: &[&str]) -> Self {
        Self::start_spawned(
            tandem()
                .args(["serve", "--listen", "127.0.0.1:0", "--token", TOKEN])
                .args(extra),
        )
    }

    fn start_with(cmd: &mut Command) -> Self {
        Self::start_spawned(cmd.args(["serve", "--listen", "127.0.0.1:0", "--token", TOKEN]))
    }

    fn start_spawned(cmd: &mut Command) -> Self {
        let mut child = cmd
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
