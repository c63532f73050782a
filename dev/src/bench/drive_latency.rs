//! `tandem-dev bench drive`: key press → HighCmd latency of manual drive,
//! from the page in headless Chromium or from the native console under
//! Xvfb, measured as the robot sees it. The server runs the
//! go1 backend against the stand-in Go1 and MIGHTY (tandem-standins, in
//! this process); the stand-in Go1 stamps each HighCmd on arrival
//! (CLOCK_MONOTONIC, the same clock the key press is stamped on), and a
//! latency is the first walk command that moves after the press.
//!
//! Each round measures two presses:
//! - **W while the deadman is held**: Shift is down, the drive is entered
//!   and holding still; W goes down. This is what an operator feels while
//!   positioning: keyboard → frame → the transport's timer → `/ws/drive`
//!   → the control thread's next tick → the Go1 link.
//! - **Shift+W from idle**: the deadman's first press, which also has to
//!   bring the server into manual drive (`POST /api/control/manual`, then
//!   the console's next target after the entry).
//!
//! Keys go in as a user's would: through the DevTools protocol's
//! `Input.dispatchKeyEvent` into the page, through `xdotool` (XTEST) into
//! the native console's X display.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use serde_json::json;
use tandem_core::go1::Mode;
use tandem_standins::fake_go1::{FakeGo1Config, FakeGo1Peer, ReceivedCmd};
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};

use tandem_dev::cdp::Browser;

use super::server::BenchServer;
use super::ui_native::NativeConsole;

/// Which console presses the keys.
#[derive(Debug, Clone)]
pub enum Console {
    /// The page in headless Chromium at this executable.
    Browser(PathBuf),
    /// The native console (the served `tandem`'s `ui`) under Xvfb.
    Native,
}

/// The measured latencies (ms), one per round.
#[derive(Debug, Clone, Default)]
pub struct DriveLatencies {
    /// W pressed while the deadman is held.
    pub while_held_ms: Vec<f64>,
    /// Shift+W pressed from idle.
    pub from_idle_ms: Vec<f64>,
}

/// Arrival of each HighCmd at the stand-in and whether it moves.
type Arrivals = Arc<Mutex<Vec<(Instant, bool)>>>;

fn moving(r: &ReceivedCmd) -> bool {
    r.cmd.mode == Mode::WALK
        && (r.cmd.velocity_m_per_s.iter().any(|v| *v != 0.0) || r.cmd.yaw_speed_rad_per_s != 0.0)
}

/// Keys a console can be given.
#[derive(Debug, Clone, Copy)]
enum K {
    Shift,
    W,
}

trait Keyboard {
    fn key(&mut self, key: K, down: bool) -> anyhow::Result<()>;
    /// What the console says of its drive, for a failure.
    fn said(&mut self) -> String;
}

/// The page, with whether Shift is down (an event's modifiers say so, as
/// a keyboard's do: a Shift key-up already has Shift off).
struct Page {
    browser: Browser,
    shift: bool,
}

impl Keyboard for Page {
    fn key(&mut self, key: K, down: bool) -> anyhow::Result<()> {
        let (name, code, vk) = match key {
            K::Shift => {
                self.shift = down;
                ("Shift", "ShiftLeft", 16)
            }
            K::W if self.shift => ("W", "KeyW", 87),
            K::W => ("w", "KeyW", 87),
        };
        let kind = if down { "keyDown" } else { "keyUp" };
        self.browser.call(
            "Input.dispatchKeyEvent",
            json!({"type": kind, "key": name, "code": code,
                   "windowsVirtualKeyCode": vk,
                   "modifiers": if self.shift { 8 } else { 0 }}),
        )?;
        Ok(())
    }

    fn said(&mut self) -> String {
        self.browser
            .probe()
            .ok()
            .flatten()
            .map_or_else(String::new, |p| {
                format!(
                    "; the page says {} / {} at frame {}",
                    p["values"]["drive"], p["values"]["drive_link"], p["values"]["frame"]
                )
            })
    }
}

/// `xdotool` on the console's display.
struct Xdo(String);

impl Keyboard for Xdo {
    fn key(&mut self, key: K, down: bool) -> anyhow::Result<()> {
        let name = match key {
            K::Shift => "shift",
            K::W => "w",
        };
        xdotool(&self.0, &[if down { "keydown" } else { "keyup" }, name])
    }

    fn said(&mut self) -> String {
        String::new()
    }
}

fn xdotool(display: &str, args: &[&str]) -> anyhow::Result<()> {
    let status = Command::new("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .status()
        .context("run xdotool (apt-get install xdotool)")?;
    anyhow::ensure!(status.success(), "xdotool {args:?}: {status}");
    Ok(())
}

/// Runs `rounds` rounds against `bin serve --backend go1`.
///
/// # Errors
/// A stand-in, the server or the console did not start, or a press
/// brought no motion within 3 s.
pub fn bench_drive(bin: &Path, console: &Console, rounds: usize) -> anyhow::Result<DriveLatencies> {
    let scratch = std::env::temp_dir().join(format!("tandem-bench-drive-{}", std::process::id()));
    std::fs::create_dir_all(&scratch)?;
    let arrivals = Arrivals::default();
    let sink_arrivals = Arc::clone(&arrivals);
    let robot = FakeGo1Peer::spawn(
        FakeGo1Config::default(),
        Some(Box::new(move |r: &ReceivedCmd| {
            let now = Instant::now();
            sink_arrivals
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .push((now, moving(r)));
        })),
    )
    .context("the stand-in Go1")?;
    let cup = FakeMighty::start(FakeMightyConfig::default()).context("the stand-in MIGHTY")?;
    let extra = [
        "--backend".to_owned(),
        "go1".to_owned(),
        "--robot".to_owned(),
        robot.local_addr().to_string(),
        "--local-port".to_owned(),
        "0".to_owned(),
        "--sensor".to_owned(),
        cup.slave_path().display().to_string(),
    ];
    let server = BenchServer::spawn_with(bin, &scratch, &extra)?;
    wait(Duration::from_secs(20), "both links ok", || {
        let s = server.state()?;
        Ok(s["links"]["robot"] == "ok" && s["links"]["sensor"] == "ok")
    })?;
    let result = match console {
        Console::Browser(exe) => {
            let profile = scratch.join("chromium");
            let mut page = Browser::launch(exe, &server.page_url(""), &profile, 1280, 720)?;
            wait(Duration::from_secs(120), "the page's IDLE banner", || {
                Ok(page
                    .probe()?
                    .is_some_and(|p| p["values"]["banner"] == "IDLE"))
            })?;
            page.call(
                "Emulation.setFocusEmulationEnabled",
                json!({"enabled": true}),
            )?;
            page.click(640.0, 400.0)?;
            rounds_of(
                &mut Page {
                    browser: page,
                    shift: false,
                },
                &server,
                &arrivals,
                rounds,
            )
        }
        Console::Native => {
            let ui = NativeConsole::launch(bin, &server, &scratch, 1280, 800)?;
            let display = ui.display().to_owned();
            xdotool(
                &display,
                &[
                    "search",
                    "--sync",
                    "--name",
                    "tandem",
                    "windowfocus",
                    "--sync",
                ],
            )?;
            xdotool(&display, &["mousemove", "640", "400"])?;
            rounds_of(&mut Xdo(display), &server, &arrivals, rounds)
        }
    };
    drop(server);
    let _ = std::fs::remove_dir_all(&scratch);
    result
}

fn rounds_of(
    keys: &mut dyn Keyboard,
    server: &BenchServer,
    arrivals: &Arrivals,
    rounds: usize,
) -> anyhow::Result<DriveLatencies> {
    let mut out = DriveLatencies::default();
    for _ in 0..rounds {
        settle(server, arrivals)?;
        let t0 = Instant::now();
        keys.key(K::Shift, true)?;
        keys.key(K::W, true)?;
        out.from_idle_ms.push(
            first_motion_after(arrivals, t0)
                .with_context(|| format!("Shift+W from idle: {}{}", said(server), keys.said()))?,
        );
        std::thread::sleep(Duration::from_millis(300));
        keys.key(K::W, false)?;
        // The deadman still held: the drive ramps to rest and holds still.
        wait(Duration::from_secs(3), "rest with the deadman held", || {
            Ok(still_for(arrivals, Duration::from_millis(200)))
        })?;
        let t1 = Instant::now();
        keys.key(K::W, true)?;
        out.while_held_ms
            .push(first_motion_after(arrivals, t1).with_context(|| {
                format!("W with the deadman held: {}{}", said(server), keys.said())
            })?);
        std::thread::sleep(Duration::from_millis(200));
        keys.key(K::W, false)?;
        keys.key(K::Shift, false)?;
    }
    Ok(out)
}

/// What the server says of its control and drive, for a failure.
fn said(server: &BenchServer) -> String {
    server.state().map_or_else(
        |e| format!("the server's state: {e}"),
        |s| {
            format!(
                "the server says control {}, links {} and drive {}",
                s["control"], s["links"], s["drive"]
            )
        },
    )
}

/// Idle, and the robot's commands still.
fn settle(server: &BenchServer, arrivals: &Arrivals) -> anyhow::Result<()> {
    wait(Duration::from_secs(5), "idle and still", || {
        Ok(server.state()?["control"] == "idle" && still_for(arrivals, Duration::from_millis(300)))
    })
    .with_context(|| {
        let a = arrivals.lock().unwrap_or_else(PoisonError::into_inner);
        format!(
            "{}; {} commands at the stand-in, the last {:?} ago, moving: {:?}",
            said(server),
            a.len(),
            a.last().map(|(t, _)| t.elapsed()),
            a.last().map(|(_, m)| *m)
        )
    })?;
    arrivals
        .lock()
        .unwrap_or_else(PoisonError::into_inner)
        .clear();
    Ok(())
}

/// No moving command for `span`, and commands arriving.
fn still_for(arrivals: &Arrivals, span: Duration) -> bool {
    let a = arrivals.lock().unwrap_or_else(PoisonError::into_inner);
    let now = Instant::now();
    a.last()
        .is_some_and(|(t, _)| now - *t < Duration::from_millis(50))
        && a.iter()
            .rev()
            .take_while(|(t, _)| now - *t < span)
            .all(|(_, m)| !m)
}

fn first_motion_after(arrivals: &Arrivals, t0: Instant) -> anyhow::Result<f64> {
    let mut found = None;
    wait(
        Duration::from_secs(3),
        "a moving HighCmd after the press",
        || {
            let a = arrivals.lock().unwrap_or_else(PoisonError::into_inner);
            found = a.iter().find(|(t, m)| *m && *t > t0).map(|(t, _)| *t);
            Ok(found.is_some())
        },
    )?;
    let t = found.context("checked")?;
    Ok((t - t0).as_secs_f64() * 1e3)
}

/// Polls `ok` every 10 ms until it holds.
fn wait(
    within: Duration,
    what: &str,
    mut ok: impl FnMut() -> anyhow::Result<bool>,
) -> anyhow::Result<()> {
    let start = Instant::now();
    loop {
        if ok()? {
            return Ok(());
        }
        if start.elapsed() > within {
            bail!("{what}: not within {within:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}
