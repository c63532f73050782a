//! One HTTP/1 connection: the socket carrying its registry place, the
//! service that marks requests begun and ended, and the task that serves
//! it until it closes, is evicted for the cap, times out, or the server
//! shuts down.
//!
//! Timeouts: hyper's own header timeout starts when it waits
//! for a head, which on a keep-alive connection is the whole idle time, so
//! the two clocks are kept here instead, from the connection's phase: a
//! connection waiting for a request (fresh or keep-alive) is closed after
//! the idle timeout; once the first byte of a head arrives, the head must
//! be complete within the header timeout (slowloris). A request in
//! progress has no deadline; at the cap it can still be closed for a
//! newcomer (see `registry`).

use std::future::{Future, poll_fn};
use std::io;
use std::pin::{Pin, pin};
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::Router;
use axum::body::Body;
use axum::extract::Request;
use http_body_util::BodyExt;
use hyper::body::Incoming;
use hyper_util::rt::TokioIo;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::TcpStream;
use tokio::sync::watch;
use tower::ServiceExt;

use super::registry::{Closed, Connections, Phase, Slot, SlotGuard};

/// The accepted socket with its place in the registry: the place is freed
/// when the socket is dropped, also after a WebSocket upgrade took it.
#[derive(Debug)]
pub struct TrackedIo {
    tcp: TcpStream,
    guard: SlotGuard,
}

impl TrackedIo {
    /// Wraps an accepted socket.
    #[must_use]
    pub fn new(tcp: TcpStream, guard: SlotGuard) -> Self {
        Self { tcp, guard }
    }
}

impl AsyncRead for TrackedIo {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        let before = buf.filled().len();
        let r = Pin::new(&mut this.tcp).poll_read(cx, buf);
        if buf.filled().len() > before {
            this.guard.slot().bytes_read();
        }
        r
    }
}

impl AsyncWrite for TrackedIo {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.get_mut().tcp).poll_write(cx, buf)
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().tcp).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().tcp).poll_shutdown(cx)
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.get_mut().tcp).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.tcp.is_write_vectored()
    }
}

/// The two clocks of a connection.
#[derive(Debug, Clone, Copy)]
pub struct Timeouts {
    /// From the first byte of a head to its end.
    pub header: Duration,
    /// Without a request.
    pub idle: Duration,
}

/// When the connection's current phase runs out, and what that is.
fn deadline(slot: &Slot, t: Timeouts) -> Option<(tokio::time::Instant, Closed)> {
    match slot.phase() {
        Phase::Idle => Some((slot.since() + t.idle, Closed::IdleTimeout)),
        Phase::Head => Some((slot.since() + t.header, Closed::HeaderTimeout)),
        Phase::Busy | Phase::Upgraded | Phase::Evicting => None,
    }
}

/// How a connection's task ended.
enum Ending {
    Served,
    Evicted,
    TimedOut(Closed),
}

/// Serves one connection to its end (see the module docs).
pub async fn serve_connection(
    tcp: TcpStream,
    guard: SlotGuard,
    router: Router,
    timeouts: Timeouts,
    connections: Arc<Connections>,
    mut shutdown: watch::Receiver<bool>,
) {
    let slot = guard.slot().clone();
    let service = {
        let slot = slot.clone();
        hyper::service::service_fn(move |req: Request<Incoming>| {
            slot.request_began();
            let ended = RequestEnd(slot.clone());
            let router = router.clone();
            async move {
                let response = router.oneshot(req.map(Body::new)).await?;
                // The response body carries the marker: the request ends
                // when hyper has sent (or dropped) the body.
                Ok::<_, std::convert::Infallible>(response.map(move |body| {
                    Body::new(body.map_frame(move |frame| {
                        let _ = &ended;
                        frame
                    }))
                }))
            }
        })
    };
    let conn = hyper::server::conn::http1::Builder::new()
        .serve_connection(TokioIo::new(TrackedIo::new(tcp, guard)), service)
        .with_upgrades();
    let mut conn = pin!(conn);
    let mut evicted = pin!(slot.evict.notified());
    let mut stopping = pin!(shutdown.changed());
    let mut draining = false;
    let far = tokio::time::Instant::now() + Duration::from_secs(86_400 * 365);
    let mut timer = pin!(tokio::time::sleep_until(far));
    let ending = poll_fn(|cx| {
        if let Poll::Ready(result) = conn.as_mut().poll(cx) {
            if let Err(e) = result {
                tracing::trace!("connection: {e}");
            }
            return Poll::Ready(Ending::Served);
        }
        if evicted.as_mut().poll(cx).is_ready() {
            return Poll::Ready(Ending::Evicted);
        }
        if !draining && stopping.as_mut().poll(cx).is_ready() {
            // Idle connections close now, requests in progress finish.
            draining = true;
            conn.as_mut().graceful_shutdown();
            cx.waker().wake_by_ref();
            return Poll::Pending;
        }
        // The phase may have moved while hyper ran (a byte arrived, a
        // response ended): the deadline follows it.
        let (at, why) = deadline(&slot, timeouts).map_or((far, None), |(at, w)| (at, Some(w)));
        if timer.deadline() != at {
            timer.as_mut().reset(at);
        }
        if let (Some(why), Poll::Ready(())) = (why, timer.as_mut().poll(cx)) {
            return Poll::Ready(Ending::TimedOut(why));
        }
        Poll::Pending
    })
    .await;
    match ending {
        Ending::Served => slot.upgraded(),
        Ending::Evicted => {}
        Ending::TimedOut(why) => connections.closed(why),
    }
}

/// Marks the request ended when dropped (with the response body).
struct RequestEnd(Arc<Slot>);

impl Drop for RequestEnd {
    fn drop(&mut self) {
        self.0.request_ended();
    }
}
