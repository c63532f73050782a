//! The server side of the dashboard's benches: a `tandem serve` child
//! process (sim backend unless told otherwise, loopback, a fixed token,
//! recordings in a scratch folder) started from any binary, so one
//! invocation can time an old build against a new one; or a running server
//! given by address and token. Plus the one small HTTP/1.0 client the
//! benches need for the API. (`tandem bench estop` has its own child
//! server in the binary: this crate is not part of the product.)

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use anyhow::{Context, bail};

/// The token of the servers the bench starts.
pub const TOKEN: &str = "bench-ui-token-0123456789";

/// A server the bench talks to.
#[derive(Debug)]
pub struct BenchServer {
    /// Its address.
    pub addr: SocketAddr,
    /// Its API token.
    pub token: String,
    /// The child process and its recordings folder, when the bench started it.
    child: Option<(Child, PathBuf)>,
}

impl BenchServer {
    /// Starts `bin serve` on a free loopback port and waits for the URL
    /// line it prints.
    ///
    /// # Errors
    /// The binary did not start or printed no URL line within 60 s.
    pub fn spawn(bin: &Path, scratch: &Path) -> anyhow::Result<Self> {
        Self::spawn_with(bin, scratch, &[])
    }

    /// [`Self::spawn`] with more `serve` flags (`--backend go1 …`).
    ///
    /// # Errors
    /// As [`Self::spawn`].
    pub fn spawn_with(bin: &Path, scratch: &Path, extra: &[String]) -> anyhow::Result<Self> {
        let recordings = scratch.join("recordings");
        std::fs::create_dir_all(&recordings)?;
        let mut child = Command::new(bin)
            .args(["serve", "--listen", "127.0.0.1:0", "--token", TOKEN])
            .arg("--recordings")
            .arg(&recordings)
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .with_context(|| format!("starting {} serve", bin.display()))?;
        let stdout = child.stdout.take().context("the server's stdout")?;
        let (tx, rx) = std::sync::mpsc::sync_channel(1);
        std::thread::Builder::new()
            .name("bench-serve-stdout".into())
            .spawn(move || {
                let mut reader = BufReader::new(stdout);
                let mut line = String::new();
                let _ = reader.read_line(&mut line);
                let _ = tx.send(line);
                let _ = std::io::copy(&mut reader, &mut std::io::sink());
            })?;
        let mut server = Self {
            addr: SocketAddr::from(([127, 0, 0, 1], 0)),
            token: TOKEN.to_owned(),
            child: Some((child, recordings)),
        };
        let line = rx
            .recv_timeout(Duration::from_secs(60))
            .context("no URL line from the server within 60 s")?;
        let addr = line
            .trim()
            .strip_prefix("Tandem dashboard: http://")
            .and_then(|rest| rest.split('/').next())
            .with_context(|| format!("unexpected URL line {line:?}"))?;
        server.addr = addr.parse().with_context(|| format!("address {addr:?}"))?;
        Ok(server)
    }

    /// A running server (left running afterwards).
    #[must_use]
    pub fn remote(addr: SocketAddr, token: String) -> Self {
        Self {
            addr,
            token,
            child: None,
        }
    }

    /// The dashboard's URL, with `query` (`&k=v…`) appended.
    #[must_use]
    pub fn page_url(&self, query: &str) -> String {
        format!("http://{}/?token={}{query}", self.addr, self.token)
    }

    /// An authorised request: status and body.
    ///
    /// # Errors
    /// No complete answer within 5 s.
    pub fn api(&self, method: &str, path: &str, body: &str) -> anyhow::Result<(u16, String)> {
        exchange(self.addr, method, path, &self.token, body)
    }

    /// `GET /api/state` as JSON.
    ///
    /// # Errors
    /// No answer, not 200, or not JSON.
    pub fn state(&self) -> anyhow::Result<serde_json::Value> {
        let (status, body) = self.api("GET", "/api/state", "")?;
        if status != 200 {
            bail!("GET /api/state: HTTP {status}: {body}");
        }
        serde_json::from_str(&body).context("GET /api/state: not JSON")
    }

    /// Starts the controller and the scripted person walking an arc for
    /// `move_time_s`, so the plots and the top-down view keep moving.
    ///
    /// # Errors
    /// The server refused either request.
    pub fn walk(&self, move_time_s: f64) -> anyhow::Result<()> {
        let scenario = format!(r#"{{"scenario":"arc","move_time_s":{move_time_s}}}"#);
        for (path, body) in [
            ("/api/control/start", "{}"),
            ("/api/sim/scenario", scenario.as_str()),
        ] {
            let (status, reply) = self.api("POST", path, body)?;
            if status != 200 {
                bail!("POST {path}: HTTP {status}: {reply}");
            }
        }
        Ok(())
    }
}

impl Drop for BenchServer {
    fn drop(&mut self) {
        if let Some((mut child, recordings)) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_dir_all(recordings);
        }
    }
}

/// One HTTP/1.0 exchange on a fresh connection.
fn exchange(
    addr: SocketAddr,
    method: &str,
    path: &str,
    token: &str,
    body: &str,
) -> anyhow::Result<(u16, String)> {
    let timeout = Duration::from_secs(5);
    let mut s = TcpStream::connect_timeout(&addr, timeout).with_context(|| format!("{addr}"))?;
    s.set_read_timeout(Some(timeout))?;
    s.set_write_timeout(Some(timeout))?;
    let head = format!(
        "{method} {path} HTTP/1.0\r\nHost: {addr}\r\nAuthorization: Bearer {token}\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    );
    s.write_all(head.as_bytes())?;
    let mut raw = Vec::new();
    s.read_to_end(&mut raw)
        .with_context(|| format!("{method} {path}"))?;
    let text = String::from_utf8_lossy(&raw);
    let (head, body) = text
        .split_once("\r\n\r\n")
        .with_context(|| format!("{method} {path}: no HTTP answer"))?;
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .with_context(|| format!("{method} {path}: status line {head:?}"))?;
    Ok((status, body.to_owned()))
}
