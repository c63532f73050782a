//! A running `tandem serve` for the dashboard tests (sim backend, a free
//! port, a fixed token), with a blocking HTTP helper. Killed on drop.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Child, Stdio};
use std::time::Duration;

use serde_json::Value;

use crate::support::tandem;

/// The token the dashboard tests serve with.
pub const TOKEN: &str = "ui-e2e-token-0123456789";

/// A `tandem serve` child process.
pub struct Served {
    child: Child,
    /// `127.0.0.1:PORT`.
    pub addr: String,
}

impl Served {
    /// Starts the server on a free port and waits for its URL line.
    pub fn start() -> Self {
        Self::start_on("127.0.0.1:0")
    }

    /// Starts the server on `listen` and waits for its URL line.
    pub fn start_on(listen: &str) -> Self {
        let mut child = tandem()
            .args(["serve", "--listen", listen, "--token", TOKEN])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn tandem serve");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        std::thread::Builder::new()
            .name("ui-e2e-stdout".into())
            .spawn(move || {
                let mut reader = BufReader::new(stdout);
                let mut line = String::new();
                let _ = reader.read_line(&mut line);
                let _ = tx.send(line);
                // Keep draining so the server never blocks on a full pipe.
                let _ = std::io::copy(&mut reader, &mut std::io::sink());
            })
            .expect("reader thread");
        let line = rx
            .recv_timeout(Duration::from_secs(30))
            .expect("the URL line within 30 s");
        let url = line
            .trim()
            .strip_prefix("Tandem dashboard: ")
            .unwrap_or_else(|| panic!("URL line: {line:?}"));
        let addr = url
            .trim_start_matches("http://")
            .split('/')
            .next()
            .expect("host:port")
            .to_owned();
        Self { child, addr }
    }

    /// The dashboard page with the token in its URL.
    pub fn page_url(&self) -> String {
        format!("http://{}/?token={TOKEN}", self.addr)
    }

    /// The base URL.
    pub fn base_url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// One authorised request: (status, JSON body or Null).
    pub fn api(&self, method: &str, path: &str, body: Option<&str>) -> (u16, Value) {
        let (status, _, body) = request(&self.addr, method, path, Some(TOKEN), body, &[]);
        (status, serde_json::from_slice(&body).unwrap_or(Value::Null))
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A blocking HTTP/1.0 request: (status, headers in lower case, body).
pub fn request(
    addr: &str,
    method: &str,
    path: &str,
    token: Option<&str>,
    body: Option<&str>,
    headers: &[(&str, &str)],
) -> (u16, Vec<(String, String)>, Vec<u8>) {
    let mut s = TcpStream::connect(addr).expect("connect");
    s.set_read_timeout(Some(Duration::from_secs(10)))
        .expect("timeout");
    let mut head = format!("{method} {path} HTTP/1.0\r\nHost: {addr}\r\n");
    if let Some(t) = token {
        head.push_str(&format!("Authorization: Bearer {t}\r\n"));
    }
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    let body = body.unwrap_or("");
    if !body.is_empty() {
        head.push_str("Content-Type: application/json\r\n");
    }
    head.push_str(&format!("Content-Length: {}\r\n\r\n{body}", body.len()));
    s.write_all(head.as_bytes()).expect("write");
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).expect("read");
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("end of headers");
    let head = String::from_utf8_lossy(&raw[..split]).to_string();
    let mut lines = head.lines();
    let status = lines
        .next()
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|c| c.parse().ok())
        .unwrap_or(0);
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_owned()))
        .collect();
    (status, headers, raw[split + 4..].to_vec())
}

/// Whether a test that needs `what` should run: present, or absent outside
/// CI (skipped, loudly). In CI (`CI=true`) a missing tool fails the test.
pub fn required(what: &str, present: bool) -> bool {
    if present {
        return true;
    }
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    assert!(
        !ci,
        "{what} is missing and CI=true: scripts/prerequisites.sh installs it"
    );
    eprintln!(
        "\n*** SKIPPED: {what} is not installed (scripts/prerequisites.sh installs it) ***\n"
    );
    false
}

/// Where the dashboard tests leave their screenshots for a person to see.
pub fn screenshot_dir() -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("screenshots");
    std::fs::create_dir_all(&dir).expect("screenshot dir");
    dir
}
