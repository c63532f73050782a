//! A running `tandem serve` for the end-to-end tests: spawned with a fixed
//! token, found through the one URL line it prints, reached over HTTP and
//! the telemetry WebSocket, and killed on drop.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use super::http::{request, request_async};
use super::tandem;
use super::ws::{self, Ws};

/// The token every test server runs with.
pub const TOKEN: &str = "e2e-token-0123456789";

/// `tandem serve --listen LISTEN --token TOKEN`, to add flags to.
pub fn serve_command(listen: &str) -> Command {
    let mut cmd = tandem();
    cmd.args(["serve", "--listen", listen, "--token", TOKEN]);
    cmd
}

/// A `tandem serve` child process.
pub struct Served {
    pub child: Child,
    /// `127.0.0.1:PORT`.
    pub addr: String,
    /// The Foxglove port's `ws://127.0.0.1:PORT`, when it serves one.
    pub foxglove: Option<String>,
}

impl Served {
    /// The sim backend on a free port.
    pub fn start() -> Self {
        Self::start_args(&[])
    }

    /// The sim backend on a free port, with extra flags.
    pub fn start_args(extra: &[&str]) -> Self {
        Self::spawn(serve_command("127.0.0.1:0").args(extra))
    }

    /// The sim backend on `listen` (a restart on the same port).
    pub fn start_on(listen: &str) -> Self {
        Self::spawn(&mut serve_command(listen))
    }

    /// Spawns `cmd` (a `tandem serve` with `--token TOKEN`) and waits for its
    /// URL line. Its stdout is drained after that so it never blocks.
    pub fn spawn(cmd: &mut Command) -> Self {
        let foxglove = cmd.get_args().any(|a| a == "--foxglove");
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn tandem serve");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        std::thread::Builder::new()
            .name("e2e-serve-stdout".into())
            .spawn(move || {
                let mut reader = BufReader::new(stdout);
                let mut line = String::new();
                let _ = reader.read_line(&mut line);
                if foxglove {
                    let _ = reader.read_line(&mut line);
                }
                let _ = tx.send(line);
                let _ = std::io::copy(&mut reader, &mut std::io::sink());
            })
            .expect("reader thread");
        let line = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("the URL line within 30 s");
        let mut lines = line.lines();
        let first = lines.next().unwrap_or_default();
        let foxglove = foxglove.then(|| {
            let second = lines.next().unwrap_or_default();
            let url = second
                .strip_prefix("Tandem Foxglove: ")
                .unwrap_or_else(|| panic!("Foxglove line: {second:?}"));
            url.split(' ').next().expect("ws://host:port").to_owned()
        });
        let url = first
            .trim()
            .strip_prefix("Tandem dashboard: http://")
            .unwrap_or_else(|| panic!("URL line: {line:?}"));
        assert!(url.ends_with(&format!("/?token={TOKEN}")), "{url}");
        let addr = url.split('/').next().expect("host:port").to_owned();
        Self {
            child,
            addr,
            foxglove,
        }
    }

    /// `http://ADDR`.
    pub fn base_url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// The dashboard page with the token in its URL.
    pub fn page_url(&self) -> String {
        format!("http://{}/?token={TOKEN}", self.addr)
    }

    /// The telemetry URL with the token and an extra `query` (`&k=v…`).
    pub fn ws_url(&self, query: &str) -> String {
        format!("ws://{}/ws/telemetry?token={TOKEN}{query}", self.addr)
    }

    /// Connects to telemetry and checks the hello, which it returns.
    pub async fn telemetry(&self, query: &str) -> (Ws, Value) {
        ws::connect(&self.ws_url(query)).await
    }

    /// Polls `GET /api/state` until `pred` holds for it; panics with the
    /// last state after `within`.
    pub async fn state_until(&self, within: Duration, pred: impl Fn(&Value) -> bool) -> Value {
        let start = Instant::now();
        loop {
            let (_, s) = self.api("GET", "/api/state", None).await;
            if pred(&s) {
                return s;
            }
            assert!(start.elapsed() < within, "not within {within:?}: {s}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// An authorised request: (status, JSON body or `Null`).
    pub async fn api(&self, method: &str, path: &str, body: Option<Value>) -> (u16, Value) {
        let r = request_async(&self.addr, method, path, Some(TOKEN), body).await;
        (r.status, r.json())
    }

    /// An authorised request: (status, body text).
    pub async fn api_text(&self, method: &str, path: &str, body: Option<Value>) -> (u16, String) {
        let r = request_async(&self.addr, method, path, Some(TOKEN), body).await;
        (r.status, r.text())
    }

    /// A request with any token or none: (status, JSON body or `Null`).
    pub async fn http(
        &self,
        method: &str,
        path: &str,
        token: Option<&str>,
        body: Option<Value>,
    ) -> (u16, Value) {
        let r = request_async(&self.addr, method, path, token, body).await;
        (r.status, r.json())
    }

    /// An authorised GET of raw bytes (a CSV, an MCAP file).
    pub async fn get_bytes(&self, path: &str) -> (u16, Vec<u8>) {
        let r = request_async(&self.addr, "GET", path, Some(TOKEN), None).await;
        (r.status, r.body)
    }

    /// [`Self::api`] for a test without a runtime.
    pub fn api_blocking(&self, method: &str, path: &str, body: Option<&str>) -> (u16, Value) {
        let r = request(&self.addr, method, path, Some(TOKEN), body, &[]);
        (r.status, r.json())
    }

    /// Starts the controller and a scripted person move (`scenario` is the
    /// body of `POST /api/sim/scenario`), so there is something to watch.
    pub fn start_scenario(&self, scenario: &str) {
        for (path, body) in [
            ("/api/control/start", "{}"),
            ("/api/sim/scenario", scenario),
        ] {
            let (status, reply) = self.api_blocking("POST", path, Some(body));
            assert_eq!(status, 200, "POST {path}: {reply}");
        }
    }

    /// Sends SIGTERM.
    pub fn sigterm(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(status.success());
    }

    /// The exit status, if it exits within `within`.
    pub fn wait_exit(&mut self, within: Duration) -> Option<ExitStatus> {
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
