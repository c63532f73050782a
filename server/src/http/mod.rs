//! Serving the HTTP API with bounded resources (the
//! e-stop of DESIGN §8 must always get in).
//!
//! `axum::serve` has no cap on connections, no header or idle timeout,
//! and answers an accept error by sleeping a whole second, so a flood of
//! idle clients took every descriptor and the e-stop timed out. This
//! accept loop instead:
//! - raises the descriptor limit at start and caps open connections below
//!   it ([`limits`]);
//! - never waits on a request: at the cap the oldest quiet connection is
//!   closed for the newcomer ([`registry`]); only while many of those are
//!   still closing does it wait, at most 20 ms, for them to let go;
//! - closes idle connections and slow heads on their own clocks, and sets
//!   TCP keepalive for half-open peers ([`conn`]);
//! - backs off 5 ms after a failed accept (EMFILE and the like), counts
//!   it, and closes a quiet connection so the next accept can succeed.

mod conn;
mod limits;
mod registry;

use std::sync::Arc;
use std::time::Duration;

use axum::Router;
use tokio::net::TcpListener;
use tokio::sync::watch;

pub use conn::Timeouts;
pub use limits::{
    DESCRIPTOR_RESERVE, DescriptorLimit, HttpConfig, connection_cap, raise_descriptor_limit,
};
pub use registry::{
    Admission, ConnectionReport, Connections, EVICTION_SLACK, EVICTION_WAIT, Phase,
};

/// Pause after a failed accept: short enough that an e-stop waiting in
/// the backlog is taken within a few ms once a descriptor is free, long
/// enough not to spin on a persistent error.
pub const ACCEPT_BACKOFF: Duration = Duration::from_millis(5);

/// Raises the descriptor limit and builds the registry of connections
/// with its cap, logging both.
#[must_use]
pub fn connections_at_start(config: &HttpConfig, websocket_clients: usize) -> Connections {
    let limit = match raise_descriptor_limit() {
        Ok(l) => {
            if l.soft > l.soft_before {
                tracing::info!(
                    "descriptor limit raised from {} to {} (the hard limit)",
                    l.soft_before,
                    l.soft
                );
            } else {
                tracing::info!("descriptor limit {} (hard {})", l.soft, l.hard);
            }
            l.soft
        }
        Err(e) => {
            tracing::warn!("reading the descriptor limit: {e}; assuming 1024");
            1024
        }
    };
    let cap = connection_cap(config.max_connections, limit);
    if cap < config.max_connections {
        tracing::warn!(
            "at most {cap} connections (server.max_connections = {}, lowered to the descriptor limit {limit} − {DESCRIPTOR_RESERVE})",
            config.max_connections
        );
    }
    if cap <= websocket_clients + 16 {
        tracing::warn!(
            "at most {cap} connections but {websocket_clients} WebSocket clients allowed: \
             telemetry clients could leave too little room for REST; raise the descriptor limit"
        );
    }
    Connections::new(cap, limit)
}

/// Accepts and serves connections until `shutdown` becomes true (or its
/// sender is dropped); then stops accepting, lets connections finish and
/// returns when every HTTP connection has closed.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    config: HttpConfig,
    connections: Arc<Connections>,
    mut shutdown: watch::Receiver<bool>,
) {
    let timeouts = Timeouts {
        header: config.header_timeout,
        idle: config.idle_timeout,
    };
    loop {
        let accepted = tokio::select! {
            biased;
            changed = shutdown.changed() => {
                if changed.is_err() || *shutdown.borrow() {
                    break;
                }
                continue;
            }
            accepted = listener.accept() => accepted,
        };
        let tcp = match accepted {
            Ok((tcp, _peer)) => tcp,
            Err(e) => {
                connections.accept_failed();
                if is_out_of_descriptors(&e) {
                    connections.make_room();
                }
                tracing::debug!("accept: {e}");
                tokio::time::sleep(ACCEPT_BACKOFF).await;
                continue;
            }
        };
        connections.wait_for_evictions(EVICTION_WAIT).await;
        let guard = match connections.admit() {
            Admission::Admitted(guard) => guard,
            // Closed at once: dropping the socket.
            Admission::Refused => continue,
        };
        limits::tune_socket(&tcp, config.tcp_keepalive);
        if let Some(bytes) = config.send_buffer
            && let Err(e) = socket2::SockRef::from(&tcp).set_send_buffer_size(bytes)
        {
            tracing::debug!("SO_SNDBUF refused: {e}");
        }
        tokio::spawn(conn::serve_connection(
            tcp,
            guard,
            router.clone(),
            timeouts,
            connections.clone(),
            shutdown.clone(),
        ));
    }
    drop(listener);
    while connections.http_open() > 0 {
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

/// EMFILE, ENFILE, ENOBUFS, ENOMEM: the process or the system is out of
/// something a connection needs.
fn is_out_of_descriptors(e: &std::io::Error) -> bool {
    matches!(
        e.raw_os_error(),
        Some(nix::libc::EMFILE | nix::libc::ENFILE | nix::libc::ENOBUFS | nix::libc::ENOMEM)
    )
}
