//! Telemetry in the browser: the page's WebSocket through ewebsock,
//! reconnected with [`Backoff`] from [`TelemetryFeed::poll`] (the browser
//! has no threads to sleep on; the app polls at least a few times a second).

use web_time::{Duration, Instant};

use super::{Backoff, Endpoint, FeedEvent, TelemetryFeed};
use crate::model::telemetry;

/// The real telemetry feed for the browser.
pub struct WebFeed {
    url: String,
    wake: std::sync::Arc<dyn Fn() + Send + Sync>,
    socket: Option<(ewebsock::WsSender, ewebsock::WsReceiver)>,
    backoff: Backoff,
    retry_at: Option<Instant>,
    /// Set by [`TelemetryFeed::reconnect`]; reported on the next poll.
    dropped_because: Option<String>,
}

impl std::fmt::Debug for WebFeed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebFeed")
            .field("url", &self.url)
            .finish_non_exhaustive()
    }
}

impl WebFeed {
    /// A feed of `endpoint`'s telemetry; connects on the first poll.
    #[must_use]
    pub fn new(endpoint: &Endpoint, wake: impl Fn() + Send + Sync + 'static) -> Self {
        Self {
            url: web_telemetry_url(endpoint),
            wake: std::sync::Arc::new(wake),
            socket: None,
            backoff: Backoff::default(),
            retry_at: Some(Instant::now()),
            dropped_because: None,
        }
    }

    fn closed(&mut self, reason: String, out: &mut Vec<FeedEvent>) {
        self.socket = None;
        let retry_in_s = self.backoff.failed();
        self.retry_at = Some(Instant::now() + Duration::from_secs_f64(retry_in_s));
        out.push(FeedEvent::Closed { reason, retry_in_s });
    }
}

impl TelemetryFeed for WebFeed {
    fn poll(&mut self, out: &mut Vec<FeedEvent>) {
        if let Some(reason) = self.dropped_because.take() {
            self.closed(reason, out);
        }
        if self.socket.is_none() && self.retry_at.is_some_and(|t| Instant::now() >= t) {
            self.retry_at = None;
            let attempt = self.backoff.attempting();
            out.push(FeedEvent::Connecting { attempt });
            let wake = std::sync::Arc::clone(&self.wake);
            match ewebsock::connect_with_wakeup(
                &self.url,
                ewebsock::Options::default(),
                move || wake(),
            ) {
                Ok(pair) => self.socket = Some(pair),
                Err(e) => self.closed(format!("cannot open WebSocket: {e}"), out),
            }
        }
        while let Some(event) = self.socket.as_ref().and_then(|(_, rx)| rx.try_recv()) {
            match event {
                ewebsock::WsEvent::Opened => {
                    self.backoff.succeeded();
                    out.push(FeedEvent::Opened);
                }
                ewebsock::WsEvent::Message(ewebsock::WsMessage::Text(text)) => {
                    if let Some(msg) = telemetry::parse(&text) {
                        out.push(FeedEvent::Message(msg));
                    }
                }
                ewebsock::WsEvent::Message(_) => {}
                ewebsock::WsEvent::Error(e) => self.closed(format!("connection lost: {e}"), out),
                ewebsock::WsEvent::Closed => {
                    self.closed("server closed the connection".into(), out);
                }
            }
        }
    }

    fn reconnect(&mut self, reason: &str) {
        // Dropping ewebsock's sender closes the socket; what it had queued
        // goes with the receiver.
        if self.socket.take().is_some() {
            self.dropped_because = Some(reason.to_owned());
        }
    }
}

/// Milliseconds of records the page has the server gather into one
/// message: each message is an event on the page's main thread, and at the
/// pump's 2 ms flush that is 500 a second (docs/dashboard.md, "Speed in
/// the browser"). 10 ms: five ticks a message, well inside a frame.
const PAGE_BATCH_MS: u32 = 10;

/// The telemetry URL the page opens: every record, gathered.
fn web_telemetry_url(endpoint: &Endpoint) -> String {
    let url = endpoint.telemetry_url();
    let sep = if url.contains('?') { '&' } else { '?' };
    format!("{url}{sep}batch_ms={PAGE_BATCH_MS}")
}
