//! `tandem serve [--config tandem.toml] [--backend sim|go1|go2] [--listen ADDR]
//! [--token T]` plus the go1 backend's `--robot ADDR --local-port P
//! --level-flag F --stand idle|zero-walk`, the go2 backend's `--interface
//! IFACE --domain N`, both robots' `--sensor PATH --calibration FILE
//! --shadow`
//! (docs/hardware.md), `--foxglove ADDR [--foxglove-allow-remote]
//! [--foxglove-control]` (docs/foxglove.md) and `--ros2 [--ros2-domain N]
//! [--ros2-namespace NS] [--ros2-control]` (docs/ros2.md): binds the socket, resolves the configuration (flags over
//! `TANDEM_TOKEN` over the file over defaults) and runs the server until
//! SIGINT or SIGTERM.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_server::api::PageFile;
use tandem_server::backend::BackendKind;
use tandem_server::config::go1::{Go1Settings, parse_level_flag};
use tandem_server::config::go2::{Go2Settings, MAX_DOMAIN};
use tandem_server::config::ros2_base::Ros2BaseSettings;
use tandem_server::config::{check_token, check_tokens_differ};
use tandem_server::links::go1_udp::StandCommand;
use tandem_server::{ConfigFile, Listeners, ServerConfig};

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// The embedded simulator.
    Sim,
    /// The Unitree Go1 + MIGHTY cup.
    Go1,
    /// The Unitree Go2 (DDS) + MIGHTY cup.
    Go2,
    /// A ROS 2 mobile base (Twist on --cmd-vel, Odometry on --odom) +
    /// MIGHTY cup.
    Ros2,
}

/// Arguments of `tandem serve`.
#[derive(Debug, Default, Args)]
pub struct ServeArgs {
    /// Configuration file (TOML; unknown keys are errors).
    #[arg(long, value_name = "tandem.toml")]
    pub config: Option<PathBuf>,
    /// Backend (default: sim).
    #[arg(long, value_enum)]
    pub backend: Option<BackendArg>,
    /// Listen address (default 127.0.0.1:8080; port 0 picks a free one).
    #[arg(long, value_name = "ADDR")]
    pub listen: Option<String>,
    /// The operator's token: the dashboard's URL, the native console
    /// (default: TANDEM_TOKEN, the file's, else random).
    #[arg(long, value_name = "T")]
    pub token: Option<String>,
    /// The automation token, for scripts: it may not reset an e-stop a
    /// person pressed, drive by hand, or start the robot unless the
    /// operator armed automation (default: TANDEM_SCRIPT_TOKEN, `[server]
    /// script_token`, else random; printed at start).
    #[arg(long, value_name = "T")]
    pub script_token: Option<String>,
    /// Record every start … stop as a trial (log CSV + MCAP) in this
    /// directory (default `recordings/`, or `[recordings] dir`).
    #[arg(long, value_name = "DIR")]
    pub recordings: Option<PathBuf>,
    /// Serve the Foxglove WebSocket protocol here (Foxglove, Lichtblick;
    /// docs/foxglove.md), e.g. 127.0.0.1:8765; default `[foxglove] listen`,
    /// else off.
    #[arg(long, value_name = "ADDR")]
    pub foxglove: Option<String>,
    /// Allow a non-loopback `--foxglove` address (the protocol has no
    /// authentication).
    #[arg(long)]
    pub foxglove_allow_remote: bool,
    /// Allow parameter sets and the start/stop/reset services on the
    /// Foxglove port (without: read-only, the e-stop only).
    #[arg(long)]
    pub foxglove_control: bool,
    /// Join the ROS 2 graph on DDS (docs/ros2.md): the wrench, cmd_vel,
    /// /tf, /diagnostics and the telemetry record; default `[ros2]
    /// enabled`, else off.
    #[arg(long)]
    pub ros2: bool,
    /// The DDS domain (the lab's ROS_DOMAIN_ID; default `[ros2] domain`,
    /// else 0).
    #[arg(long, value_name = "N")]
    pub ros2_domain: Option<u16>,
    /// The namespace of Tandem's topics (default `[ros2] namespace`, else
    /// /tandem).
    #[arg(long, value_name = "NS")]
    pub ros2_namespace: Option<String>,
    /// Read the e-stop and stop topics from ROS 2 (without: publish only,
    /// no reader at all).
    #[arg(long)]
    pub ros2_control: bool,
    #[command(flatten)]
    pub go1: Go1Args,
}

/// `--stand`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StandArg {
    /// Mode 0: stand in the default posture.
    Idle,
    /// Mode 2 at zero velocity: trot in place.
    ZeroWalk,
}

/// The robot backends' flags (over `[go1]` and `[go2]` of the file).
#[derive(Debug, Clone, Default, Args)]
pub struct Go1Args {
    /// The Go1 (default 192.168.123.161:8082; Wi-Fi: 192.168.12.1:8082).
    #[arg(long, value_name = "ADDR")]
    pub robot: Option<String>,
    /// Local UDP port for the Go1 link (default 8090; 0 picks one).
    #[arg(long, value_name = "P")]
    pub local_port: Option<u16>,
    /// HighCmd levelFlag, decimal or hex (default 0xEE; some non-EDU dogs want 0x00).
    #[arg(long, value_name = "F", value_parser = parse_level_flag)]
    pub level_flag: Option<u8>,
    /// What a stop sends (default idle).
    #[arg(long, value_enum)]
    pub stand: Option<StandArg>,
    /// The MIGHTY serial port or a pty (default: the first /dev/ttyACM*).
    #[arg(long, value_name = "PATH")]
    pub sensor: Option<PathBuf>,
    /// Calibration JSON (default: the authors' constants).
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode: the controller runs on the live sensor and
    /// robot state, the robot is sent only the stand command until the
    /// operator leaves shadow (`PUT /api/shadow`; default `[go1] shadow`
    /// or `[go2] shadow`).
    #[arg(long)]
    pub shadow: bool,
    /// Go2: the network interface on the robot's network, a name (eth0)
    /// or its address (default: every interface).
    #[arg(long, value_name = "IFACE")]
    pub interface: Option<String>,
    /// ROS 2 base: its command topic, `geometry_msgs/msg/Twist`
    /// (default `[ros2_base] cmd_vel`, else /cmd_vel).
    #[arg(long, value_name = "TOPIC")]
    pub cmd_vel: Option<String>,
    /// ROS 2 base: its odometry topic, `nav_msgs/msg/Odometry` (default
    /// `[ros2_base] odom`, else /odom).
    #[arg(long, value_name = "TOPIC")]
    pub odom: Option<String>,
    /// Go2: the DDS domain (default 0, the robot's).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(0..=i64::from(MAX_DOMAIN)))]
    pub domain: Option<u16>,
}

impl Go1Args {
    /// Lays the flags over the `[ros2_base]` settings.
    fn apply_ros2_base(&self, base: &mut Ros2BaseSettings) {
        if let Some(t) = &self.cmd_vel {
            base.cmd_vel = t.clone();
        }
        if let Some(t) = &self.odom {
            base.odom = t.clone();
        }
        if let Some(s) = &self.sensor {
            base.sensor = Some(s.clone());
        }
        if let Some(c) = &self.calibration {
            base.calibration = Some(c.clone());
        }
        base.shadow |= self.shadow;
    }

    /// Lays the flags over the `[go2]` settings.
    fn apply_go2(&self, go2: &mut Go2Settings) {
        if let Some(i) = &self.interface {
            go2.interface = Some(i.clone());
        }
        if let Some(d) = self.domain {
            go2.domain = d;
        }
        if let Some(s) = &self.sensor {
            go2.sensor = Some(s.clone());
        }
        if let Some(c) = &self.calibration {
            go2.calibration = Some(c.clone());
        }
        go2.shadow |= self.shadow;
    }

    /// Lays the flags over the file's settings.
    ///
    /// # Errors
    /// An unparsable `--robot`.
    fn apply(&self, go1: &mut Go1Settings) -> anyhow::Result<()> {
        if let Some(robot) = &self.robot {
            go1.robot_addr = robot
                .parse()
                .with_context(|| format!("--robot {robot}: must be an IP address and port"))?;
        }
        if let Some(p) = self.local_port {
            go1.local_port = p;
        }
        if let Some(f) = self.level_flag {
            go1.level_flag = f;
        }
        if let Some(s) = self.stand {
            go1.stand = match s {
                StandArg::Idle => StandCommand::Idle,
                StandArg::ZeroWalk => StandCommand::ZeroWalk,
            };
        }
        if let Some(s) = &self.sensor {
            go1.sensor = Some(s.clone());
        }
        if let Some(c) = &self.calibration {
            go1.calibration = Some(c.clone());
        }
        go1.shadow |= self.shadow;
        Ok(())
    }
}

/// The configuration these flags describe.
///
/// # Errors
/// An unreadable or invalid file, address or token.
pub fn resolve(args: &ServeArgs) -> anyhow::Result<ServerConfig> {
    let file = match &args.config {
        Some(path) => ConfigFile::read(path)?,
        None => ConfigFile::default(),
    };
    let mut config = file.validate()?;
    if let Some(b) = args.backend {
        config.backend = match b {
            BackendArg::Sim => BackendKind::Sim,
            BackendArg::Go1 => BackendKind::Go1,
            BackendArg::Go2 => BackendKind::Go2,
            BackendArg::Ros2 => BackendKind::Ros2,
        };
    }
    args.go1.apply(&mut config.go1)?;
    args.go1.apply_go2(&mut config.go2);
    args.go1.apply_ros2_base(&mut config.ros2_base);
    config.ros2_base.dds_topics()?;
    if let Some(dir) = &args.recordings {
        config.recordings_dir = Some(dir.clone());
    }
    if let Some(listen) = &args.listen {
        config.listen = listen
            .parse()
            .with_context(|| format!("--listen {listen}: must be an IP address and port"))?;
    }
    if let Some(at) = &args.foxglove {
        config.foxglove.listen = Some(
            at.parse()
                .with_context(|| format!("--foxglove {at}: must be an IP address and port"))?,
        );
    }
    config.foxglove.allow_remote |= args.foxglove_allow_remote;
    config.foxglove.control |= args.foxglove_control;
    config.foxglove.check()?;
    config.ros2.enabled |= args.ros2;
    if let Some(domain) = args.ros2_domain {
        config.ros2.domain = domain;
    }
    if let Some(ns) = &args.ros2_namespace {
        config.ros2.namespace.clone_from(ns);
    }
    config.ros2.control |= args.ros2_control;
    config.ros2.check()?;
    let from_env = std::env::var("TANDEM_TOKEN").ok().filter(|t| !t.is_empty());
    if let Some(token) = args.token.clone().or(from_env) {
        check_token(&token).map_err(|rule| anyhow::anyhow!("token {rule}"))?;
        config.token = Some(token);
    }
    let from_env = std::env::var("TANDEM_SCRIPT_TOKEN")
        .ok()
        .filter(|t| !t.is_empty());
    if let Some(token) = args.script_token.clone().or(from_env) {
        check_token(&token).map_err(|rule| anyhow::anyhow!("script token {rule}"))?;
        config.script_token = Some(token);
    }
    if let Some(script) = &config.script_token {
        check_tokens_differ(config.token.as_deref(), script)
            .map_err(|rule| anyhow::anyhow!("--script-token {rule}"))?;
    }
    Ok(config)
}

/// Logs go to stderr (stdout carries the one URL line); `TANDEM_LOG`
/// filters them (default `info`).
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_env("TANDEM_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,rustdds=warn"));
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(filter)
        .try_init();
}

/// The request runtime: two workers that accept connections and answer
/// requests (the control thread is separate, and the streams run on the
/// server's own streaming workers, `tandem_server::streaming`), under
/// SCHED_FIFO at `fanout_priority` if it is > 0.
///
/// # Errors
/// The OS refused the threads.
pub fn runtime(fanout_priority: u8) -> anyhow::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("tandem-async")
        .on_thread_start(move || {
            if fanout_priority > 0
                && let Err(e) = tandem_server::realtime::set_current_thread_fifo(fanout_priority)
            {
                tracing::warn!("async worker: {e}");
            }
        })
        .enable_all()
        .build()
        .context("starting the async runtime")
}

/// Resolves when SIGINT or SIGTERM arrives.
async fn shutdown_signal() {
    use tokio::signal::unix::{SignalKind, signal};
    match signal(SignalKind::terminate()) {
        Ok(mut term) => {
            tokio::select! {
                _ = tokio::signal::ctrl_c() => {}
                _ = term.recv() => {}
            }
        }
        Err(e) => {
            tracing::warn!("no SIGTERM handler ({e}); SIGINT only");
            let _ = tokio::signal::ctrl_c().await;
        }
    }
}

/// The dashboard the server serves at `/`: tandem-web's bundle, embedded
/// in this binary (the server library itself carries no page, so it builds
/// and tests without the wasm step).
fn dashboard_page(path: &str) -> Option<PageFile> {
    tandem_web::asset(path).map(|a| PageFile {
        mime: a.mime,
        etag: a.etag,
        size: a.size,
        gzip: a.gzip,
    })
}

/// Fault injection for the end-to-end test of the panic fail-safe: when
/// set, a task panics this many milliseconds after start.
pub const PANIC_AFTER_ENV: &str = "TANDEM_TEST_PANIC_AFTER_MS";

/// Runs the server.
///
/// # Errors
/// Invalid configuration, a socket that cannot be bound, or a start-up
/// failure of the server.
pub fn run(args: &ServeArgs) -> anyhow::Result<()> {
    init_logging();
    let config = resolve(args)?;
    let http = std::net::TcpListener::bind(config.listen)
        .with_context(|| format!("binding {}", config.listen))?;
    let rt = runtime(config.telemetry.fanout_priority)?;
    if let Some(ms) = std::env::var(PANIC_AFTER_ENV)
        .ok()
        .and_then(|v| v.parse().ok())
    {
        tracing::warn!("{PANIC_AFTER_ENV}={ms}: a task will panic after {ms} ms");
        rt.spawn(async move {
            tokio::time::sleep(std::time::Duration::from_millis(ms)).await;
            panic!("injected panic ({PANIC_AFTER_ENV})");
        });
    }
    rt.block_on(tandem_server::run(
        Listeners { http },
        config,
        Some(dashboard_page),
        shutdown_signal(),
    ))
    .context("server")
}
