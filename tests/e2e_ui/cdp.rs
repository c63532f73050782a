//! A small Chrome DevTools Protocol client for the browser test: headless
//! Chromium (Debian's `chromium`) started on a fresh profile, driven over
//! its page WebSocket (evaluate, click, screenshot). No node, no npm.

use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// The Chromium executable: `$TANDEM_CHROMIUM`, or the first of the usual
/// names on `PATH`.
pub fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TANDEM_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|p| p.is_file())
}

/// A running headless Chromium with one page attached.
pub struct Browser {
    child: Child,
    socket: tokio_tungstenite::tungstenite::WebSocket<TcpStream>,
    next_id: u64,
}

impl Browser {
    /// Starts Chromium on `url` with its profile in `profile_dir`, sized
    /// `width`×`height` CSS pixels at device pixel ratio 1.
    pub fn launch(exe: &Path, url: &str, profile_dir: &Path, width: u32, height: u32) -> Self {
        let child = Command::new(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--enable-unsafe-swiftshader",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--window-size={width},{height}"))
            .arg(format!("--user-data-dir={}", profile_dir.display()))
            .arg(url)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromium");
        let port = wait_for_port(profile_dir);
        let page = page_socket_url(port);
        let stream = TcpStream::connect(("127.0.0.1", port)).expect("connect to devtools");
        stream
            .set_read_timeout(Some(Duration::from_secs(60)))
            .expect("timeout");
        let (socket, _) = tokio_tungstenite::tungstenite::client(page.as_str(), stream)
            .expect("devtools handshake");
        let mut browser = Self {
            child,
            socket,
            next_id: 1,
        };
        browser.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
        );
        browser
    }

    /// Sends one command and waits for its result (events are skipped).
    #[allow(clippy::needless_pass_by_value)] // callers build it in place
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        let msg = json!({"id": id, "method": method, "params": params}).to_string();
        self.socket.send(msg.into()).expect("send to devtools");
        loop {
            let tokio_tungstenite::tungstenite::Message::Text(text) =
                self.socket.read().expect("read from devtools")
            else {
                continue;
            };
            let v: Value = serde_json::from_str(text.as_str()).expect("devtools json");
            if v["id"] == id {
                assert!(v.get("error").is_none(), "{method}: {v}");
                return v["result"].clone();
            }
        }
    }

    /// Evaluates a JS expression in the page (promises awaited).
    pub fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
        );
        r["result"]["value"].clone()
    }

    /// A left click at CSS pixel (x, y): the pointer moves there, rests a
    /// moment, then presses and releases at once.
    ///
    /// egui times a click by its frames: a release more than 0.8 s of frame
    /// time after its press is a drag, not a click. On a busy CI machine
    /// SwiftShader frames can come that far apart, so a pause between press
    /// and release (as a person makes) could straddle two slow frames and
    /// lose the click. Back to back, both land in one frame, or two adjacent.
    pub fn click(&mut self, x: f64, y: f64) {
        self.call(
            "Input.dispatchMouseEvent",
            json!({"type": "mouseMoved", "x": x, "y": y}),
        );
        std::thread::sleep(Duration::from_millis(100));
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1}),
            );
        }
    }

    /// A PNG screenshot of the page.
    pub fn screenshot_png(&mut self) -> Vec<u8> {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}));
        base64_decode(r["data"].as_str().expect("screenshot data"))
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Chromium writes the DevTools port into `DevToolsActivePort` in the
/// profile once it listens.
fn wait_for_port(profile_dir: &Path) -> u16 {
    let file = profile_dir.join("DevToolsActivePort");
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        if let Ok(text) = std::fs::read_to_string(&file)
            && let Some(port) = text.lines().next().and_then(|l| l.trim().parse().ok())
        {
            return port;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("chromium did not open its DevTools port within 30 s");
}

/// The WebSocket URL of the first page target.
fn page_socket_url(port: u16) -> String {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let body = http_get(&format!("127.0.0.1:{port}"), "/json/list", None).1;
        let list: Value = serde_json::from_str(&body).unwrap_or(Value::Null);
        let page = list.as_array().and_then(|targets| {
            targets
                .iter()
                .find(|t| t["type"] == "page")
                .and_then(|t| t["webSocketDebuggerUrl"].as_str())
                .map(str::to_owned)
        });
        if let Some(url) = page {
            return url;
        }
        assert!(Instant::now() < deadline, "no page target: {body}");
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The DevTools HTTP endpoint's body for `path` (empty on any failure,
/// the caller retries).
fn http_get(host_port: &str, path: &str, _bearer: Option<&str>) -> (u16, String) {
    use std::io::{Read, Write};
    let Ok(mut s) = TcpStream::connect(host_port) else {
        return (0, String::new());
    };
    let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
    let req = format!("GET {path} HTTP/1.1\r\nHost: {host_port}\r\nConnection: close\r\n\r\n");
    if s.write_all(req.as_bytes()).is_err() {
        return (0, String::new());
    }
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    match text.split_once("\r\n\r\n") {
        Some((_, body)) => (200, body.to_owned()),
        None => (0, String::new()),
    }
}

fn base64_decode(text: &str) -> Vec<u8> {
    let value = |c: u8| -> Option<u32> {
        Some(u32::from(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        }))
    };
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0);
    for v in text.bytes().filter_map(value) {
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    out
}

/// Decodes a PNG to RGBA8 pixels and its size.
pub fn decode_png(bytes: &[u8]) -> (Vec<u8>, u32, u32) {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("png size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    buf.truncate(info.buffer_size());
    (buf, info.width, info.height)
}

/// How many distinct colours an RGBA image has (capped at 10,000): a blank
/// page has one or two.
pub fn distinct_colours(rgba: &[u8]) -> usize {
    let mut seen = std::collections::HashSet::new();
    for px in rgba.chunks_exact(4) {
        seen.insert([px[0], px[1], px[2]]);
        if seen.len() >= 10_000 {
            break;
        }
    }
    seen.len()
}

/// The fraction of pixels that differ between two same-sized images.
pub fn changed_fraction(a: &[u8], b: &[u8]) -> f64 {
    let n = a.len().min(b.len()) / 4;
    let changed = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p[..3] != q[..3])
        .count();
    changed as f64 / n.max(1) as f64
}

#[test]
fn base64_round_trip() {
    assert_eq!(base64_decode("aGVsbG8gd29ybGQ="), b"hello world");
    assert_eq!(base64_decode("AAEC"), [0, 1, 2]);
}
