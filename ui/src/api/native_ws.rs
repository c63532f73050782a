//! Telemetry on native: a named thread holds the WebSocket, parses each
//! message off the UI thread, and reconnects with [`Backoff`] whenever the
//! server goes away. Events cross to the UI through a bounded queue; when
//! the UI falls behind, messages are dropped and counted, never waited for.

use std::net::{TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use tungstenite::Message;

use super::{Backoff, Endpoint, FeedEvent, TelemetryFeed};
use crate::model::telemetry;

const QUEUE: usize = 1024;
const POLL: Duration = Duration::from_millis(200);

/// The real telemetry feed for the native app. Dropping it stops the thread.
#[derive(Debug)]
pub struct NativeFeed {
    events: Receiver<FeedEvent>,
    dropped: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    restart: Restart,
}

/// Why the app wants the open connection dropped, for the worker to take.
type Restart = Arc<Mutex<Option<String>>>;

impl NativeFeed {
    /// Starts the connection thread; `wake` is called after each event.
    ///
    /// # Errors
    /// The OS refused to start a thread.
    pub fn start(endpoint: &Endpoint, wake: impl Fn() + Send + 'static) -> std::io::Result<Self> {
        let (tx, events) = sync_channel(QUEUE);
        let dropped = Arc::new(AtomicU64::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let restart = Restart::default();
        let worker = Worker {
            restart: Arc::clone(&restart),
            url: endpoint.telemetry_url(),
            tx,
            dropped: Arc::clone(&dropped),
            stop: Arc::clone(&stop),
            wake: Box::new(wake),
        };
        std::thread::Builder::new()
            .name("tandem-ui-telemetry".into())
            .spawn(move || worker.run())?;
        Ok(Self {
            events,
            dropped,
            stop,
            restart,
        })
    }
}

impl Drop for NativeFeed {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

impl TelemetryFeed for NativeFeed {
    fn poll(&mut self, out: &mut Vec<FeedEvent>) {
        out.extend(self.events.try_iter());
        let dropped = self.dropped.swap(0, Ordering::Relaxed);
        if dropped > 0 {
            out.push(FeedEvent::LocalDrop(dropped));
        }
    }

    fn reconnect(&mut self, reason: &str) {
        *self.restart.lock().unwrap_or_else(PoisonError::into_inner) = Some(reason.to_owned());
    }
}

struct Worker {
    url: String,
    restart: Restart,
    tx: SyncSender<FeedEvent>,
    dropped: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    wake: Box<dyn Fn() + Send>,
}

impl Worker {
    fn run(self) {
        let mut backoff = Backoff::default();
        while !self.stopped() {
            let attempt = backoff.attempting();
            self.emit(FeedEvent::Connecting { attempt });
            let reason = match self.connect() {
                Ok(socket) => {
                    // A request made before this connection is not about it.
                    self.take_restart();
                    backoff.succeeded();
                    self.emit(FeedEvent::Opened);
                    self.read_until_closed(socket)
                }
                Err(e) => e,
            };
            let retry_in_s = backoff.failed();
            self.emit(FeedEvent::Closed { reason, retry_in_s });
            self.sleep(Duration::from_secs_f64(retry_in_s));
        }
    }

    fn connect(&self) -> Result<tungstenite::WebSocket<TcpStream>, String> {
        connect(&self.url, POLL)
    }

    fn read_until_closed(&self, mut socket: tungstenite::WebSocket<TcpStream>) -> String {
        loop {
            if self.stopped() {
                // Best effort: the peer may already be gone.
                let _ = socket.close(None);
                return "dashboard closed".into();
            }
            if let Some(reason) = self.take_restart() {
                let _ = socket.close(None);
                return reason;
            }
            match socket.read() {
                Ok(Message::Text(text)) => {
                    if let Some(msg) = telemetry::parse(text.as_str()) {
                        self.emit(FeedEvent::Message(msg));
                    }
                }
                Ok(Message::Close(frame)) => {
                    return frame.map_or_else(
                        || "server closed the connection".into(),
                        |f| format!("server closed the connection: {}", f.reason),
                    );
                }
                Ok(_) => {}
                Err(tungstenite::Error::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => return format!("connection lost: {e}"),
            }
        }
    }

    fn emit(&self, event: FeedEvent) {
        match self.tx.try_send(event) {
            Ok(()) => (self.wake)(),
            Err(TrySendError::Full(_)) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
            Err(TrySendError::Disconnected(_)) => self.stop.store(true, Ordering::Relaxed),
        }
    }

    fn take_restart(&self) -> Option<String> {
        self.restart
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }

    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn sleep(&self, total: Duration) {
        let step = Duration::from_millis(50);
        let mut left = total;
        while !left.is_zero() && !self.stopped() {
            let now = left.min(step);
            std::thread::sleep(now);
            left -= now;
        }
    }
}

/// Opens a WebSocket to `url` over plain TCP (no TLS: the lab LAN), with
/// Nagle off and reads that give up after `read_timeout`.
pub(super) fn connect(
    url: &str,
    read_timeout: Duration,
) -> Result<tungstenite::WebSocket<TcpStream>, String> {
    let uri: tungstenite::http::Uri = url.parse().map_err(|e| format!("bad URL: {e}"))?;
    let host = uri.host().unwrap_or("127.0.0.1");
    let port = uri.port_u16().unwrap_or(80);
    let addr = (host, port)
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {host}: {e}"))?
        .next()
        .ok_or_else(|| format!("no address for {host}"))?;
    let stream = TcpStream::connect_timeout(&addr, Duration::from_secs(2))
        .map_err(|e| format!("cannot connect to {addr}: {e}"))?;
    stream
        .set_read_timeout(Some(read_timeout))
        .map_err(|e| e.to_string())?;
    stream.set_nodelay(true).map_err(|e| e.to_string())?;
    let (socket, _response) =
        tungstenite::client(url, stream).map_err(|e| format!("WebSocket handshake failed: {e}"))?;
    Ok(socket)
}
