//! The server of `tandem bench estop`: a `tandem serve` child process
//! (loopback, a fixed token, recordings in a scratch folder), so the load
//! and the timers run in this process and the server under test in its
//! own, as a lab's clients would. Plus the one small HTTP/1.0 request the
//! bench needs for `GET /api/state`.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use anyhow::{Context, bail};

/// The token of the servers the bench starts.
const TOKEN: &str = "bench-estop-token-0123456789";

/// A `tandem serve` child, killed (and its recordings removed) on drop.
#[derive(Debug)]
pub struct ServeChild {
    /// Its address.
    pub addr: SocketAddr,
    /// Its API token.
    pub token: String,
    child: Child,
    recordings: PathBuf,
}

impl ServeChild {
    /// Starts `bin serve` with `extra` flags on a free loopback port and
    /// waits for the URL line it prints.
    ///
    /// # Errors
    /// The binary did not start or printed no URL line within 60 s.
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
        // From here on a failure kills the child (Drop).
        let mut server = Self {
            addr: SocketAddr::from(([127, 0, 0, 1], 0)),
            token: TOKEN.to_owned(),
            child,
            recordings,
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

    /// `GET /api/state` as JSON.
    ///
    /// # Errors
    /// No complete answer within 5 s, not 200, or not JSON.
    pub fn state(&self) -> anyhow::Result<serde_json::Value> {
        let (status, body) = get(self.addr, "/api/state", &self.token)?;
        if status != 200 {
            bail!("GET /api/state: HTTP {status}: {body}");
        }
        serde_json::from_str(&body).context("GET /api/state: not JSON")
    }
}

impl Drop for ServeChild {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.recordings);
    }
}

/// One authorised HTTP/1.0 GET on a fresh connection: status and body.
fn get(addr: SocketAddr, path: &str, token: &str) -> anyhow::Result<(u16, String)> {
    let timeout = Duration::from_secs(5);
    let mut s = TcpStream::connect_timeout(&addr, timeout).with_context(|| format!("{addr}"))?;
    s.set_read_timeout(Some(timeout))?;
    s.set_write_timeout(Some(timeout))?;
    let head =
        format!("GET {path} HTTP/1.0\r\nHost: {addr}\r\nAuthorization: Bearer {token}\r\n\r\n");
    s.write_all(head.as_bytes())?;
    let mut raw = Vec::new();
    s.read_to_end(&mut raw)
        .with_context(|| format!("GET {path}"))?;
    let text = String::from_utf8_lossy(&raw);
    let (head, body) = text
        .split_once("\r\n\r\n")
        .with_context(|| format!("GET {path}: no HTTP answer"))?;
    let status = head
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .with_context(|| format!("GET {path}: status line {head:?}"))?;
    Ok((status, body.to_owned()))
}
