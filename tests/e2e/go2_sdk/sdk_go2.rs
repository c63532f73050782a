//! The Go2 built on Unitree's SDK2 (`tests/dds/sdk_go2.py`) as a child
//! process: its stdin for commands, its JSON lines as they come.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{Receiver, sync_channel};
use std::time::{Duration, Instant};

use serde_json::Value;

use super::script;

/// The Python robot: its stdin for commands, its JSON lines as they come.
pub struct SdkGo2 {
    child: Child,
    stdin: ChildStdin,
    lines: Receiver<Value>,
}

impl SdkGo2 {
    pub fn spawn(python: &std::path::Path) -> Self {
        let mut child = Command::new(python)
            .current_dir(script(""))
            .arg(script("sdk_go2.py"))
            .args(["--pose", "1.25", "-0.5", "0.3"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn the SDK robot");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, lines) = sync_channel(4096);
        std::thread::Builder::new()
            .name("sdk-go2-out".into())
            .spawn(move || {
                for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                    // The SDK prints its own lines ("[Server] …").
                    if let Ok(v) = serde_json::from_str::<Value>(&line) {
                        let _ = tx.send(v);
                    }
                }
            })
            .expect("reader thread");
        Self {
            child,
            stdin,
            lines,
        }
    }

    pub fn say(&mut self, line: &str) {
        writeln!(self.stdin, "{line}").expect("write to the SDK robot");
        self.stdin.flush().expect("flush");
    }

    /// Notes how many requests it has taken now; the state it last published.
    pub fn mark(&mut self, name: &str) -> Value {
        self.say(&format!("mark {name}"));
        self.event("marked", Duration::from_secs(5))["last_state"].clone()
    }

    pub fn event(&self, kind: &str, within: Duration) -> Value {
        let end = Instant::now() + within;
        while let Some(left) = end.checked_duration_since(Instant::now()) {
            match self.lines.recv_timeout(left) {
                Ok(v) if v["event"] == kind => return v,
                Ok(_) => {}
                Err(_) => break,
            }
        }
        panic!("the SDK robot said no {kind} within {within:?}");
    }

    pub fn quit(mut self) -> Value {
        self.say("quit");
        let summary = self.event("summary", Duration::from_secs(30));
        let _ = self.child.wait();
        summary
    }
}

impl Drop for SdkGo2 {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
