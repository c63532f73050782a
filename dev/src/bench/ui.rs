//! `tandem-dev bench ui`: how fast the dashboard draws in headless Chromium
//! (software WebGL on SwiftShader) and how far behind the server it runs.
//! Each run starts a `tandem serve` (from any binary, so an old build and a
//! new one are timed in one invocation, interleaved) with the scripted
//! person walking, opens the page at the given size, waits for telemetry,
//! then samples for a while: the page's probe (frames drawn, its own `fps`,
//! the newest drawn record's `drawn_t` and `drawn_seq`, its drop counters)
//! against `GET /api/state` (the server's newest tick `t` and the messages
//! lagging clients lost). Every wait is bounded.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use serde_json::Value;

use tandem_dev::cdp::Browser;

use super::server::BenchServer;
use super::ui_report::{RunReport, Sample, ServerLoss, summarise};

/// Where a run's server comes from.
#[derive(Debug, Clone)]
pub enum ServerSource {
    /// `BIN serve` started by the bench (sim backend).
    Bin(PathBuf),
    /// A running server, measured as it is: the bench starts nothing on
    /// it (it may be driving a robot).
    Remote {
        /// Its address.
        addr: SocketAddr,
        /// Its API token.
        token: String,
    },
}

/// What to run.
#[derive(Debug, Clone)]
pub struct UiBenchConfig {
    /// The servers, each run once per round, in this order.
    pub servers: Vec<ServerSource>,
    /// Rounds (A, B, A, B… for two servers).
    pub rounds: usize,
    /// Seconds of sampling per run.
    pub seconds: f64,
    /// Seconds between telemetry arriving and the sampling.
    pub warmup_s: f64,
    /// Page size (CSS pixels, device pixel ratio 1).
    pub width: u32,
    /// Page height.
    pub height: u32,
    /// The Chromium executable.
    pub chromium: PathBuf,
    /// Appended to the page's URL (`&k=v…`).
    pub query: String,
    /// Write a CPU profile and a screenshot of each run's page here.
    pub profile: Option<PathBuf>,
    /// Measure the native console under Xvfb instead of the page.
    pub native: bool,
    /// The `tandem` whose native console measures a remote server.
    pub console_bin: Option<PathBuf>,
}

/// Sampling period.
const SAMPLE_EVERY: Duration = Duration::from_millis(100);
/// How long the page may take to load and receive telemetry.
const START_WITHIN: Duration = Duration::from_secs(120);
/// Seconds of CPU profile per run, when asked for.
const PROFILE_S: f64 = 5.0;

/// Notes in the page when the app last wrote its probe (once per frame,
/// during the frame, before the GPU rasterises it).
const WATCH_PUBLISH_JS: &str = "(() => { const c = document.getElementById('tandem_canvas'); \
    window.__tandem_probe_t = performance.now(); new MutationObserver(() => { \
    window.__tandem_probe_t = performance.now(); }).observe(c, {attributes: true, \
    attributeFilter: ['data-probe']}); return true; })()";

/// One sample's read of the page: the probe and the time since it was
/// written, in one evaluation.
const READ_JS: &str = "JSON.stringify({probe: document.getElementById('tandem_canvas').dataset.probe \
    || null, since_ms: performance.now() - window.__tandem_probe_t})";

/// Runs every server `rounds` times, interleaved.
///
/// # Errors
/// A server, the browser or the page did not come up.
pub fn bench_ui(config: &UiBenchConfig) -> anyhow::Result<Vec<RunReport>> {
    let scratch = std::env::temp_dir().join(format!("tandem-bench-ui-{}", std::process::id()));
    let mut reports = Vec::new();
    for round in 0..config.rounds {
        for (i, source) in config.servers.iter().enumerate() {
            let dir = scratch.join(format!("r{round}-s{i}"));
            std::fs::create_dir_all(&dir)?;
            let report = run_one(config, source, &dir, round);
            let _ = std::fs::remove_dir_all(&dir);
            let mut report = report?;
            report.server = i;
            eprintln!("{}", report.line());
            reports.push(report);
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    Ok(reports)
}

/// A label for a server in the report.
#[must_use]
pub fn label(source: &ServerSource) -> String {
    match source {
        ServerSource::Bin(p) => p.display().to_string(),
        ServerSource::Remote { addr, .. } => addr.to_string(),
    }
}

fn run_one(
    config: &UiBenchConfig,
    source: &ServerSource,
    dir: &Path,
    round: usize,
) -> anyhow::Result<RunReport> {
    let server = match source {
        ServerSource::Bin(bin) => {
            let s = BenchServer::spawn(bin, dir)?;
            // Longer than the run, so the person is still walking at its end.
            s.walk(config.warmup_s + config.seconds + 60.0)?;
            s
        }
        ServerSource::Remote { addr, token } => BenchServer::remote(*addr, token.clone()),
    };
    let lost_before = ServerLoss::of(&server.state()?);
    if config.native {
        return run_native(config, source, &server, dir, round, lost_before);
    }
    let profile_dir = dir.join("chromium-profile");
    let mut browser = Browser::launch(
        &config.chromium,
        &server.page_url(&config.query),
        &profile_dir,
        config.width,
        config.height,
    )?;
    wait_for_telemetry(&mut browser)?;
    browser.eval(WATCH_PUBLISH_JS)?;
    std::thread::sleep(Duration::from_secs_f64(config.warmup_s));
    let load_start = loadavg();
    let start = Instant::now();
    let mut samples = Vec::new();
    let mut paint = None;
    while start.elapsed().as_secs_f64() < config.seconds {
        let at = start.elapsed().as_secs_f64();
        let read = browser.eval(READ_JS)?;
        let read: Value = read
            .as_str()
            .and_then(|t| serde_json::from_str(t).ok())
            .unwrap_or_default();
        let probe: Value = read["probe"]
            .as_str()
            .and_then(|t| serde_json::from_str(t).ok())
            .unwrap_or_default();
        paint = probe["values"]["paint"]
            .as_str()
            .map(str::to_owned)
            .or(paint);
        let state = server.state()?;
        let mut sample = Sample::read(at, &probe["values"], &state);
        sample.since_publish_s = read["since_ms"].as_f64().map(|ms| ms / 1e3);
        samples.push(sample);
        std::thread::sleep(SAMPLE_EVERY);
    }
    let lost_after = ServerLoss::of(&server.state()?);
    let load_end = loadavg();
    if let Some(out) = &config.profile {
        std::fs::create_dir_all(out)?;
        let profile = browser.cpu_profile(PROFILE_S)?;
        let file = out.join(format!("run-r{round}-{}.cpuprofile", label_file(source)));
        std::fs::write(&file, profile.to_string())?;
        let shot = file.with_extension("png");
        std::fs::write(&shot, browser.screenshot_png()?)?;
        eprintln!(
            "CPU profile: {}; the page: {}",
            file.display(),
            shot.display()
        );
        eprint!("{}", super::ui_profile::profile_summary(&profile, 25));
        let trace = browser.trace(PROFILE_S)?;
        std::fs::write(
            file.with_extension("trace.json"),
            Value::from(trace.clone()).to_string(),
        )?;
        eprint!(
            "{}",
            super::ui_profile::trace_summary(&trace, PROFILE_S, 40)
        );
    }
    drop(browser);
    let mut report = summarise(
        label(source),
        round,
        &samples,
        lost_after.since(lost_before),
        [load_start, load_end],
    );
    report.paint = paint;
    Ok(report)
}

/// [`run_one`] for the native console: the same samples, from its probe
/// file (a remote server is measured with `console_bin`'s console).
fn run_native(
    config: &UiBenchConfig,
    source: &ServerSource,
    server: &BenchServer,
    dir: &Path,
    round: usize,
    lost_before: ServerLoss,
) -> anyhow::Result<RunReport> {
    let bin = match source {
        ServerSource::Bin(bin) => bin.clone(),
        ServerSource::Remote { .. } => config
            .console_bin
            .clone()
            .context("no `tandem` for the native console")?,
    };
    let console =
        super::ui_native::NativeConsole::launch(&bin, server, dir, config.width, config.height)?;
    std::thread::sleep(Duration::from_secs_f64(config.warmup_s));
    let load_start = loadavg();
    let start = Instant::now();
    let mut samples = Vec::new();
    while start.elapsed().as_secs_f64() < config.seconds {
        samples.push(console.sample(start.elapsed().as_secs_f64(), server)?);
        std::thread::sleep(SAMPLE_EVERY);
    }
    let lost_after = ServerLoss::of(&server.state()?);
    let load_end = loadavg();
    drop(console);
    let mut report = summarise(
        format!("{} (native)", label(source)),
        round,
        &samples,
        lost_after.since(lost_before),
        [load_start, load_end],
    );
    report.paint = Some("native wgpu".to_owned());
    Ok(report)
}

fn label_file(source: &ServerSource) -> String {
    label(source)
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

/// Until the page has drawn with telemetry (more than 100 records).
fn wait_for_telemetry(browser: &mut Browser) -> anyhow::Result<()> {
    let start = Instant::now();
    loop {
        let p = browser.probe()?;
        let ticks = p
            .as_ref()
            .and_then(|p| p["values"]["ticks"].as_str())
            .and_then(|t| t.parse::<u64>().ok());
        if ticks.is_some_and(|t| t > 100) {
            return Ok(());
        }
        if start.elapsed() > START_WITHIN {
            bail!("the page showed no telemetry within {START_WITHIN:?}; its probe: {p:?}");
        }
        std::thread::sleep(Duration::from_millis(250));
    }
}

/// The 1-minute load average (0 where /proc cannot tell).
fn loadavg() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|v| v.parse().ok()))
        .unwrap_or(0.0)
}

/// The server's newest tick time in a state reply.
pub(super) fn state_t(state: &Value) -> anyhow::Result<f64> {
    state["t"].as_f64().context("GET /api/state has no `t`")
}
