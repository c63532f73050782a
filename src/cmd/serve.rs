//! `tandem serve [--config tandem.toml] [--backend sim|go1] [--listen ADDR]
//! [--token T]`: binds the socket, resolves the configuration (flags over
//! `TANDEM_TOKEN` over the file over defaults) and runs the server until
//! SIGINT or SIGTERM.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_server::backend::BackendKind;
use tandem_server::config::check_token;
use tandem_server::{ConfigFile, Listeners, ServerConfig};

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// The embedded simulator.
    Sim,
    /// The Unitree Go1 + MIGHTY cup.
    Go1,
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
    /// API token (default: TANDEM_TOKEN, the file's, else random).
    #[arg(long, value_name = "T")]
    pub token: Option<String>,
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
        };
    }
    if let Some(listen) = &args.listen {
        config.listen = listen
            .parse()
            .with_context(|| format!("--listen {listen}: must be an IP address and port"))?;
    }
    let from_env = std::env::var("TANDEM_TOKEN").ok().filter(|t| !t.is_empty());
    if let Some(token) = args.token.clone().or(from_env) {
        check_token(&token).map_err(|rule| anyhow::anyhow!("token {rule}"))?;
        config.token = Some(token);
    }
    Ok(config)
}

/// Logs go to stderr (stdout carries the one URL line); `TANDEM_LOG`
/// filters them (default `info`).
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_env("TANDEM_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_env_filter(filter)
        .try_init();
}

/// The async runtime: two workers (the control thread is separate),
/// under SCHED_FIFO at `fanout_priority` if it is > 0.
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
        shutdown_signal(),
    ))
    .context("server")
}
