//! tandem-server: the imperative shell of Tandem. It owns the 2 ms control
//! thread (a named OS thread on absolute deadlines, real-time where the OS
//! allows), the backends it drives (the embedded simulator by default), the
//! telemetry pump and WebSocket fan-out, and the REST API — see
//! `docs/server.md`.
//!
//! The dashboard's page is not part of this crate: the binary hands it over
//! ([`api::PageFiles`], tandem-web's embedded bundle), so building and
//! testing the server never compiles the UI to wasm.
//!
//! ```no_run
//! # async fn demo() -> Result<(), tandem_server::ServerError> {
//! use tandem_server::{Listeners, ServerConfig, run};
//!
//! let http = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
//! let shutdown = async { let _ = tokio::signal::ctrl_c().await; };
//! // No page: `/` answers 404 (`tandem serve` passes tandem-web's files).
//! run(Listeners { http }, ServerConfig::default(), None, shutdown).await
//! # }
//! ```

pub mod api;
pub mod backend;
pub mod clock;
pub mod config;
pub mod control;
mod error;
pub mod experiments;
pub mod foxglove;
pub mod http;
pub mod links;
pub mod live;
pub mod operator;
pub mod origin;
pub mod preflight;
pub mod preflight_board;
pub mod realtime;
pub mod recorder;
pub mod ros2;
mod server;
pub mod sign_check;
pub mod streaming;
pub mod telemetry;
pub mod trial_labels;

use std::future::Future;
use std::io::Write;

pub use api::router;
pub use config::{ConfigError, ConfigFile, ServerConfig};
pub use error::ServerError;
pub use server::{Server, dashboard_url, random_token};

/// The sockets the binary bound for the server.
#[derive(Debug)]
pub struct Listeners {
    /// HTTP + WebSocket.
    pub http: std::net::TcpListener,
}

/// Runs the server until `shutdown` resolves: installs the panic fail-safe,
/// starts the control thread and the pump, prints the dashboard URL line
/// (with the token) on stdout, serves (`page` at `/`, if given), and on
/// shutdown commands zero velocity for at least 10 ticks before returning.
/// `config.token` must be resolved (flags, `TANDEM_TOKEN`, file); without
/// one a random token is made.
///
/// # Errors
/// Start-up failures (backend, threads, sockets).
pub async fn run(
    listeners: Listeners,
    mut config: ServerConfig,
    page: Option<api::PageFiles>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), ServerError> {
    control::panic_hook::install();
    let token = match &config.token {
        Some(t) => t.clone(),
        None => random_token()?,
    };
    let script_token = match &config.script_token {
        Some(t) => t.clone(),
        None => random_token()?,
    };
    config.script_token = Some(script_token.clone());
    listeners
        .http
        .set_nonblocking(true)
        .map_err(ServerError::io("configuring the listener"))?;
    let listener = tokio::net::TcpListener::from_std(listeners.http)
        .map_err(ServerError::io("registering the listener"))?;
    let addr = listener
        .local_addr()
        .map_err(ServerError::io("reading the listen address"))?;
    if !addr.ip().is_loopback() {
        tracing::warn!(
            "listening on non-loopback address {addr}: anyone who can reach it and holds the token can move the robot"
        );
    }
    let mut server = Server::start(&config, token.clone())?;
    if let Some(files) = page {
        server = server.with_page(files);
    }
    let foxglove = match config.foxglove.listen {
        Some(at) => {
            config.foxglove.check().map_err(ServerError::Config)?;
            let listener = tokio::net::TcpListener::bind(at)
                .await
                .map_err(ServerError::io("binding the Foxglove port"))?;
            let bound = server.serve_foxglove(listener)?;
            if !bound.ip().is_loopback() {
                tracing::warn!(
                    "Foxglove port on non-loopback address {bound}: the protocol has no authentication; anyone who can reach it sees the telemetry{}",
                    if config.foxglove.control {
                        " and can set parameters and start the robot"
                    } else {
                        " and can e-stop"
                    }
                );
            }
            Some(bound)
        }
        None => None,
    };
    let ros2 = if config.ros2.enabled {
        config.ros2.check().map_err(ServerError::Config)?;
        let door = server.serve_ros2(&config.ros2)?;
        if config.ros2.control {
            tracing::warn!(
                "ROS 2 control on: anyone on DDS domain {} can e-stop and stop the robot",
                config.ros2.domain
            );
        }
        Some(door)
    } else {
        None
    };
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "Tandem dashboard: {}", dashboard_url(addr, &token));
    if let Some(at) = foxglove {
        let mode = if config.foxglove.control {
            "control"
        } else {
            "read-only"
        };
        let _ = writeln!(out, "Tandem Foxglove: ws://{at} ({mode})");
    }
    if let Some(door) = &ros2 {
        let mode = if config.ros2.control {
            "control: e-stop and stop"
        } else {
            "publish only"
        };
        let _ = writeln!(
            out,
            "Tandem ROS 2: domain {}, namespace {}, {} topics ({mode})",
            config.ros2.domain,
            config.ros2.namespace,
            door.published.len() + door.subscribed.len()
        );
    }
    let _ = writeln!(out, "Tandem automation token (scripts): {script_token}");
    let _ = out.flush();
    drop(out);
    tracing::info!(backend = config.backend.as_str(), %addr, "serving");
    let report = server.serve(listener, shutdown).await?;
    tracing::info!(
        ticks = report.stats.ticks,
        overruns = report.stats.overruns,
        zero_ticks = report.zero_ticks,
        "control loop ended"
    );
    Ok(())
}
