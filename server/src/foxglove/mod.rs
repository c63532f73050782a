//! The Foxglove WebSocket port (`tandem serve --foxglove ADDR`):
//! Foxglove and Lichtblick see the same channels as the MCAP recordings
//! (`tandem_core::foxglove::channels`), at the full 500 Hz, edit the parameters
//! through `PATCH /api/params`'s own path, and call start, stop, e-stop
//! and reset. Both subprotocols are served: `foxglove.sdk.v1` (Foxglove
//! ≥ 2, foxglove_bridge 3, the `foxglove` crate) and
//! `foxglove.websocket.v1` (Lichtblick, Foxglove Studio 1.x).
//!
//! Safety (DESIGN §8): the protocol has no authentication, so the port is
//! loopback unless allowed (`--foxglove-allow-remote`, logged as a
//! warning) and read-only unless `--foxglove-control`: no parameter sets
//! and no service but the e-stop, which is always allowed. With control
//! on, an upgrade from a web page's origin other than Foxglove's own app
//! (or `[server] allowed_origins`) is refused, so a page the operator
//! happens to have open cannot drive the robot through a loopback port.

mod hub;
mod requests;
mod services;
mod session;

use std::net::SocketAddr;
use std::sync::Arc;

use axum::Router;
use axum::extract::State;
use axum::extract::ws::WebSocketUpgrade;
use axum::http::header::{ORIGIN, SEC_WEBSOCKET_PROTOCOL};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use tandem_core::foxglove::ws::SUBPROTOCOLS;
use tokio::sync::broadcast;

pub use hub::HubBatch;

use crate::config::FoxgloveConfig;
use crate::http::Connections;
use crate::live::Live;
use crate::operator::Operator;
use crate::origin::{normalize_origin, origin_listed};
use crate::telemetry::FoxgloveStats;

/// Hub batches a session may fall behind by before it loses the oldest
/// (a batch is one pump flush, ~2 ms: about 4 s).
pub const BACKLOG_BATCHES: usize = 2048;

/// The largest message a client may send (a set of every parameter is
/// about a kilobyte).
pub const MAX_REQUEST_BYTES: usize = 1 << 20;

/// `SO_SNDBUF` of the port's sockets (the kernel doubles it): with every
/// channel subscribed a session streams about 330 kB/s, so a client that
/// stops reading fills its queue (this and its own receive window) within
/// about a second; it is then stuck in a send, and a new client takes its
/// slot (see [`crate::telemetry::ClientRegistry`]). Autotuned, the buffer
/// grew to megabytes on loopback: a non-reader looked healthy for 10–15 s
/// and every slot held so was a client locked out. A reading client over
/// a 100 ms link still has 1.3 MB/s of room.
pub const SEND_BUFFER_BYTES: usize = 64 * 1024;

/// Web origins allowed to open a control port besides `[server]
/// allowed_origins`: Foxglove's web app.
pub const FOXGLOVE_ORIGINS: [&str; 2] = ["https://app.foxglove.dev", "https://studio.foxglove.dev"];

/// What the port is built on: the operator layer for every write, the
/// loop as it shows itself, and the port's books.
#[derive(Debug)]
pub struct Pieces {
    /// Every write into the loop.
    pub op: Arc<Operator>,
    /// What the loop shows.
    pub live: Arc<Live>,
    /// The port's books (`GET /api/state` reports them).
    pub stats: Arc<FoxgloveStats>,
}

/// The Foxglove router's state.
#[derive(Debug, Clone)]
pub struct FoxgloveState {
    /// Every write into the loop.
    op: Arc<Operator>,
    /// What the loop shows.
    live: Arc<Live>,
    /// The port's books.
    stats: Arc<FoxgloveStats>,
    /// Weak: the hub holds the one sender, so its end (the pump's) ends
    /// every session.
    hub: broadcast::WeakSender<Arc<HubBatch>>,
    session_id: String,
}

impl FoxgloveState {
    /// The port's settings (kept in `GET /api/state`'s books).
    fn config(&self) -> &FoxgloveConfig {
        &self.stats.config
    }
}

/// The subprotocol to answer with: the first the client offers that is
/// served.
fn negotiate(headers: &HeaderMap) -> Option<&'static str> {
    let offered = headers.get_all(SEC_WEBSOCKET_PROTOCOL);
    offered
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .map(str::trim)
        .find_map(|p| SUBPROTOCOLS.iter().copied().find(|s| *s == p))
}

/// Whether a client with these headers may open a control port: no
/// `Origin` (a desktop app, a script), Foxglove's web app, or an origin
/// `[server] allowed_origins` lists (`file://` only where listed). `null`
/// never: any page can send it from a sandboxed iframe.
fn origin_may_control(headers: &HeaderMap, allowed: &[String]) -> bool {
    let Some(origin) = headers.get(ORIGIN) else {
        return true;
    };
    let Ok(origin) = origin.to_str() else {
        return false;
    };
    if origin_listed(origin, allowed) {
        return true;
    }
    normalize_origin(origin).is_some_and(|normal| {
        FOXGLOVE_ORIGINS
            .iter()
            .filter_map(|o| normalize_origin(o))
            .any(|o| o == normal)
    })
}

async fn upgrade(
    State(fs): State<FoxgloveState>,
    headers: HeaderMap,
    ws: WebSocketUpgrade,
) -> Response {
    let Some(protocol) = negotiate(&headers) else {
        return (
            StatusCode::BAD_REQUEST,
            format!(
                "offer a Foxglove WebSocket subprotocol: {}",
                SUBPROTOCOLS.join(" or ")
            ),
        )
            .into_response();
    };
    if fs.config().control && !origin_may_control(&headers, &fs.live.allowed_origins) {
        return (
            StatusCode::FORBIDDEN,
            "a control port refuses web pages of other origins (allowed: Foxglove's app, [server] allowed_origins)",
        )
            .into_response();
    }
    let Ok(slot) = fs.stats.clients.admit(crate::clock::now_ns()) else {
        return (
            StatusCode::SERVICE_UNAVAILABLE,
            "too many Foxglove clients, all of them reading",
        )
            .into_response();
    };
    // A client's requests are small: a megabyte bounds what one costs.
    ws.protocols([protocol])
        .max_message_size(MAX_REQUEST_BYTES)
        .max_frame_size(MAX_REQUEST_BYTES)
        .on_upgrade(move |socket| session::run(socket, fs, slot))
}

/// Serves the port on `listener` until `stopped` turns true: the hub and
/// the accept loop (with the connection cap and timeouts of
/// [`crate::http`]).
///
/// # Errors
/// The control loop has stopped already.
pub fn spawn(
    listener: tokio::net::TcpListener,
    pieces: Pieces,
    epoch_ns: u64,
    http: crate::config::HttpConfig,
    stopped: tokio::sync::watch::Receiver<bool>,
) -> Result<SocketAddr, &'static str> {
    let addr = listener
        .local_addr()
        .map_err(|_| "the Foxglove listener has no address")?;
    let (tx, _) = broadcast::channel(BACKLOG_BATCHES);
    let weak = tx.downgrade();
    let Pieces { op, live, stats } = pieces;
    hub::spawn(&live, &stats, epoch_ns, tx)?;
    let config = stats.config;
    let _ = stats.listening.set(addr);
    let session_id = format!("{}-{}", std::process::id(), epoch_ns);
    let fs = FoxgloveState {
        op,
        live,
        stats,
        hub: weak,
        session_id,
    };
    let router = Router::new().fallback(upgrade).with_state(fs);
    // Two connections a client (a reconnect overlaps its predecessor).
    let connections = Arc::new(Connections::new(config.max_clients * 2 + 4, u64::MAX));
    let http = crate::config::HttpConfig {
        send_buffer: Some(SEND_BUFFER_BYTES),
        ..http
    };
    tokio::spawn(crate::http::serve(
        listener,
        router,
        http,
        connections,
        stopped,
    ));
    Ok(addr)
}

#[cfg(test)]
mod tests;
