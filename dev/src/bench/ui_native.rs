//! `tandem-dev bench ui --native`: the native console (eframe + wgpu) under a
//! private Xvfb display, measured like the page: the same server with the
//! scripted person walking, the same samples (frames/s, staleness against
//! `GET /api/state`, telemetry lost), read from the console's
//! `--probe-file` instead of the page's `data-probe`. wgpu finds lavapipe
//! (Vulkan on llvmpipe) there, the software renderer of a machine with no
//! GPU. Needs `Xvfb`; the binary under test must know `--probe-file`.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use serde_json::Value;

use super::server::BenchServer;
use super::ui_report::Sample;

/// A child killed on drop.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A native console on its own Xvfb, writing its probe to a file.
pub struct NativeConsole {
    // Dropped in this order: the window, then its display.
    ui: Killed,
    _xvfb: Killed,
    probe: PathBuf,
    display: String,
}

impl NativeConsole {
    /// Starts Xvfb at `width`×`height` and `bin ui` on it against `server`.
    ///
    /// # Errors
    /// No Xvfb, or a console that exits or never writes its probe.
    pub fn launch(
        bin: &Path,
        server: &BenchServer,
        dir: &Path,
        width: u32,
        height: u32,
    ) -> anyhow::Result<Self> {
        let mut xvfb = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0"])
            .arg(format!("{width}x{height}x24"))
            .args(["-nolisten", "tcp"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .context("start Xvfb (apt-get install xvfb)")?;
        let mut out = xvfb.stdout.take().context("Xvfb's stdout")?;
        let xvfb = Killed(xvfb);
        let mut number = String::new();
        let mut byte = [0u8; 1];
        while out.read(&mut byte).is_ok_and(|n| n == 1) && byte[0] != b'\n' {
            number.push(char::from(byte[0]));
        }
        anyhow::ensure!(!number.trim().is_empty(), "Xvfb gave no display number");
        let probe = dir.join("native-probe.json");
        let ui = Command::new(bin)
            .args(["ui", "--server", &server.page_url("")])
            .arg("--probe-file")
            .arg(&probe)
            .env("DISPLAY", format!(":{}", number.trim()))
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .context("start the native console")?;
        let mut console = Self {
            ui: Killed(ui),
            _xvfb: xvfb,
            probe,
            display: format!(":{}", number.trim()),
        };
        let start = Instant::now();
        loop {
            if let Some(status) = console.ui.0.try_wait()? {
                bail!("the native console exited ({status}); does this binary know --probe-file?");
            }
            let ticks = console.values()["ticks"]
                .as_str()
                .and_then(|t| t.parse::<u64>().ok());
            if ticks.is_some_and(|t| t > 100) {
                return Ok(console);
            }
            if start.elapsed() > Duration::from_secs(120) {
                bail!("the native console showed no telemetry within 120 s");
            }
            std::thread::sleep(Duration::from_millis(250));
        }
    }

    /// Its X display (`:N`), for tools that type into it.
    #[must_use]
    pub fn display(&self) -> &str {
        &self.display
    }

    /// The probe's values as last written (`Null` before the first).
    #[must_use]
    pub fn values(&self) -> Value {
        std::fs::read_to_string(&self.probe)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
            .map_or(Value::Null, |p| p["values"].clone())
    }

    /// One sample at `at` (s into the run).
    ///
    /// # Errors
    /// The server did not answer its state.
    pub fn sample(&self, at: f64, server: &BenchServer) -> anyhow::Result<Sample> {
        let values = self.values();
        Ok(Sample::read(at, &values, &server.state()?))
    }
}
