//! A small Chrome DevTools Protocol client: headless Chromium (Debian's
//! `chromium`, software WebGL on SwiftShader) started on a fresh profile and
//! driven over its page WebSocket (evaluate, click, screenshot, profile).
//! No node, no npm. `tandem-dev bench ui` and `bench drive` measure the
//! dashboard with it, and the browser e2e tests (tests/e2e_ui) drive the
//! page with the same code.

use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use serde_json::{Value, json};

type Socket = tungstenite::WebSocket<TcpStream>;

/// The Chromium executable: `$TANDEM_CHROMIUM`, or the first of the usual
/// names on `PATH`.
#[must_use]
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

/// A running headless Chromium with one page attached; killed on drop.
#[derive(Debug)]
pub struct Browser {
    child: Child,
    socket: Socket,
    next_id: u64,
}

impl Browser {
    /// Starts Chromium on `url` with its profile in `profile_dir`, sized
    /// `width`×`height` CSS pixels at device pixel ratio 1.
    ///
    /// # Errors
    /// Chromium did not start, or its DevTools endpoint did not answer.
    pub fn launch(
        exe: &Path,
        url: &str,
        profile_dir: &Path,
        width: u32,
        height: u32,
    ) -> anyhow::Result<Self> {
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
            .with_context(|| format!("starting {}", exe.display()))?;
        // From here on a failure kills the child (Drop).
        let mut browser = Self::attach(child, profile_dir)?;
        browser.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
        )?;
        Ok(browser)
    }

    fn attach(mut child: Child, profile_dir: &Path) -> anyhow::Result<Self> {
        let connected = wait_for_port(profile_dir).and_then(|port| {
            let page = page_socket_url(port)?;
            let stream = TcpStream::connect(("127.0.0.1", port)).context("devtools connect")?;
            stream.set_read_timeout(Some(Duration::from_secs(60)))?;
            let (socket, _) = tungstenite::client(page.as_str(), stream)
                .map_err(|e| anyhow::anyhow!("devtools handshake: {e}"))?;
            Ok(socket)
        });
        match connected {
            Ok(socket) => Ok(Self {
                child,
                socket,
                next_id: 1,
            }),
            Err(e) => {
                let _ = child.kill();
                let _ = child.wait();
                Err(e)
            }
        }
    }

    /// Sends one command and waits for its result (events are skipped).
    ///
    /// # Errors
    /// The socket failed or the command returned an error.
    #[allow(clippy::needless_pass_by_value)] // callers build it in place
    pub fn call(&mut self, method: &str, params: Value) -> anyhow::Result<Value> {
        let id = self.next_id;
        self.next_id += 1;
        let msg = json!({"id": id, "method": method, "params": params}).to_string();
        self.socket
            .send(msg.into())
            .with_context(|| format!("sending {method} to devtools"))?;
        loop {
            let tungstenite::Message::Text(text) = self
                .socket
                .read()
                .with_context(|| format!("reading the answer to {method}"))?
            else {
                continue;
            };
            let v: Value = serde_json::from_str(text.as_str()).context("devtools JSON")?;
            if v["id"] == id {
                if let Some(e) = v.get("error") {
                    bail!("{method}: {e}");
                }
                return Ok(v["result"].clone());
            }
        }
    }

    /// Evaluates a JS expression in the page (promises awaited).
    ///
    /// # Errors
    /// As [`Self::call`].
    pub fn eval(&mut self, expression: &str) -> anyhow::Result<Value> {
        let r = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
        )?;
        Ok(r["result"]["value"].clone())
    }

    /// The dashboard's `data-probe` (ui/src/probe.rs), if it published one.
    ///
    /// # Errors
    /// As [`Self::call`].
    pub fn probe(&mut self) -> anyhow::Result<Option<Value>> {
        let js = "document.getElementById('tandem_canvas').dataset.probe || null";
        let text = self.eval(js)?;
        Ok(text.as_str().and_then(|t| serde_json::from_str(t).ok()))
    }

    /// A left click at CSS pixel (x, y): the pointer moves there, rests a
    /// moment, then presses and releases at once.
    ///
    /// egui times a click by its frames: a release more than 0.8 s of frame
    /// time after its press is a drag, not a click. On a busy CI machine
    /// SwiftShader frames can come that far apart, so a pause between press
    /// and release (as a person makes) could straddle two slow frames and
    /// lose the click. Back to back, both land in one frame, or two adjacent.
    ///
    /// # Errors
    /// As [`Self::call`].
    pub fn click(&mut self, x: f64, y: f64) -> anyhow::Result<()> {
        self.call(
            "Input.dispatchMouseEvent",
            json!({"type": "mouseMoved", "x": x, "y": y}),
        )?;
        std::thread::sleep(Duration::from_millis(100));
        for kind in ["mousePressed", "mouseReleased"] {
            self.call(
                "Input.dispatchMouseEvent",
                json!({"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1}),
            )?;
        }
        Ok(())
    }

    /// A PNG screenshot of the page.
    ///
    /// # Errors
    /// As [`Self::call`], or no image in the answer.
    pub fn screenshot_png(&mut self) -> anyhow::Result<Vec<u8>> {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}))?;
        let data = r["data"].as_str().context("no screenshot data")?;
        Ok(base64_decode(data))
    }

    /// A CPU profile of the page's main thread over `seconds` (the
    /// `.cpuprofile` JSON Chromium's DevTools open).
    ///
    /// # Errors
    /// As [`Self::call`].
    pub fn cpu_profile(&mut self, seconds: f64) -> anyhow::Result<Value> {
        self.call("Profiler.enable", json!({}))?;
        self.call("Profiler.setSamplingInterval", json!({"interval": 500}))?;
        self.call("Profiler.start", json!({}))?;
        std::thread::sleep(Duration::from_secs_f64(seconds));
        let r = self.call("Profiler.stop", json!({}))?;
        Ok(r["profile"].clone())
    }
}

impl Browser {
    /// A trace of every Chromium process over `seconds` (the Tracing
    /// domain, the categories DevTools' performance panel records, plus the
    /// GPU's, plus any in `$TANDEM_TRACE_CATEGORIES`, e.g. `gpu.angle`):
    /// its `traceEvents`.
    ///
    /// # Errors
    /// As [`Self::call`], or the trace did not arrive.
    pub fn trace(&mut self, seconds: f64) -> anyhow::Result<Vec<Value>> {
        let categories = "devtools.timeline,disabled-by-default-devtools.timeline,\
                          disabled-by-default-devtools.timeline.frame,blink,cc,gpu,viz,\
                          toplevel,v8.execute";
        let extra = std::env::var("TANDEM_TRACE_CATEGORIES").unwrap_or_default();
        let categories = if extra.is_empty() {
            categories.to_owned()
        } else {
            format!("{categories},{extra}")
        };
        self.call(
            "Tracing.start",
            json!({"categories": categories, "transferMode": "ReturnAsStream"}),
        )?;
        std::thread::sleep(Duration::from_secs_f64(seconds));
        self.call("Tracing.end", json!({}))?;
        let done = self.event("Tracing.tracingComplete", Duration::from_secs(60))?;
        let stream = done["stream"]
            .as_str()
            .context("no trace stream")?
            .to_owned();
        let mut text = String::new();
        loop {
            let chunk = self.call("IO.read", json!({"handle": stream, "size": 1 << 20}))?;
            text.push_str(chunk["data"].as_str().unwrap_or(""));
            if chunk["eof"].as_bool().unwrap_or(true) {
                break;
            }
        }
        let _ = self.call("IO.close", json!({"handle": stream}));
        let trace: Value = serde_json::from_str(&text).context("trace JSON")?;
        let events = match trace {
            Value::Array(events) => events,
            mut v => v["traceEvents"]
                .as_array_mut()
                .map(std::mem::take)
                .unwrap_or_default(),
        };
        Ok(events)
    }

    /// Waits for the event `method` and returns its params.
    fn event(&mut self, method: &str, within: Duration) -> anyhow::Result<Value> {
        let start = Instant::now();
        while start.elapsed() < within {
            let tungstenite::Message::Text(text) = self.socket.read()? else {
                continue;
            };
            let v: Value = serde_json::from_str(text.as_str()).context("devtools JSON")?;
            if v["method"] == method {
                return Ok(v["params"].clone());
            }
        }
        bail!("no {method} within {within:?}")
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
fn wait_for_port(profile_dir: &Path) -> anyhow::Result<u16> {
    let file = profile_dir.join("DevToolsActivePort");
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        if let Ok(text) = std::fs::read_to_string(&file)
            && let Some(port) = text.lines().next().and_then(|l| l.trim().parse().ok())
        {
            return Ok(port);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    bail!("chromium did not open its DevTools port within 30 s")
}

/// The WebSocket URL of the first page target.
fn page_socket_url(port: u16) -> anyhow::Result<String> {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let body = http_get(&format!("127.0.0.1:{port}"), "/json/list");
        let list: Value = serde_json::from_str(&body).unwrap_or(Value::Null);
        let page = list.as_array().and_then(|targets| {
            targets
                .iter()
                .find(|t| t["type"] == "page")
                .and_then(|t| t["webSocketDebuggerUrl"].as_str())
                .map(str::to_owned)
        });
        if let Some(url) = page {
            return Ok(url);
        }
        if Instant::now() >= deadline {
            bail!("chromium shows no page target: {body}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The DevTools HTTP endpoint's body for `path` (empty on any failure,
/// the caller retries).
fn http_get(host_port: &str, path: &str) -> String {
    use std::io::{Read, Write};
    let Ok(mut s) = TcpStream::connect(host_port) else {
        return String::new();
    };
    let _ = s.set_read_timeout(Some(Duration::from_secs(5)));
    let req = format!("GET {path} HTTP/1.1\r\nHost: {host_port}\r\nConnection: close\r\n\r\n");
    if s.write_all(req.as_bytes()).is_err() {
        return String::new();
    }
    let mut raw = Vec::new();
    let _ = s.read_to_end(&mut raw);
    let text = String::from_utf8_lossy(&raw).into_owned();
    text.split_once("\r\n\r\n")
        .map(|(_, body)| body.to_owned())
        .unwrap_or_default()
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

#[cfg(test)]
mod tests {
    #[test]
    fn base64_round_trip() {
        assert_eq!(super::base64_decode("aGVsbG8gd29ybGQ="), b"hello world");
        assert_eq!(super::base64_decode("AAEC"), [0, 1, 2]);
    }
}
