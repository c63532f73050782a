//! The drive's transport on native: a named thread asks the
//! shared drive [`Hold`] every 5 ms what is due and sends it on
//! `/ws/drive` with tungstenite, so the targets keep their rate however
//! slowly the window draws. It opens the socket on the first hold, keeps
//! it while the operator drives and for [`CLOSE_IDLE_S`] after, and reads
//! the server's hello and refusals into the shared [`DriveLink`].

use std::net::TcpStream;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use tungstenite::{Message, WebSocket};

use super::Endpoint;
use super::drive_link::{CLOSE_IDLE_S, DriveLink, DriveSocket, RETRY_S, release_json, target_json};
use crate::model::hold::{Due, Hold};

/// How often the thread looks at the hold.
const TICK: Duration = Duration::from_millis(5);
/// A read gives up after this long (the thread's only wait besides the tick).
const READ_TIMEOUT: Duration = Duration::from_millis(1);

/// The app's end: renews the hold on the thread's clock and reads the link.
#[derive(Debug)]
pub struct NativeDrive {
    hold: Arc<Mutex<Hold<[f64; 3]>>>,
    link: Arc<Mutex<DriveLink>>,
    epoch: Instant,
}

impl NativeDrive {
    /// Starts the thread; `wake` is called when the link changes.
    ///
    /// # Errors
    /// The OS refused to start a thread.
    pub fn start(endpoint: &Endpoint, wake: impl Fn() + Send + 'static) -> std::io::Result<Self> {
        let hold = Arc::new(Mutex::new(Hold::drive()));
        let link = Arc::new(Mutex::new(DriveLink::default()));
        let epoch = Instant::now();
        let worker = Worker {
            hold: Arc::clone(&hold),
            link: Arc::clone(&link),
            url: endpoint.drive_url(),
            wake: Box::new(wake),
            socket: None,
            seq: 0,
            last_active_s: 0.0,
            retry_at_s: 0.0,
        };
        std::thread::Builder::new()
            .name("tandem-ui-drive".to_owned())
            .spawn(move || worker.run(epoch))?;
        Ok(Self { hold, link, epoch })
    }

    /// Renews (or lets go of) the deadman's target now.
    pub fn renew(&self, target: Option<[f64; 3]>) {
        let now = self.epoch.elapsed().as_secs_f64();
        self.hold
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .renew(target, now);
    }

    /// What the thread knows of the connection.
    #[must_use]
    pub fn link(&self) -> DriveLink {
        self.link
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }
}

struct Worker {
    hold: Arc<Mutex<Hold<[f64; 3]>>>,
    link: Arc<Mutex<DriveLink>>,
    url: String,
    wake: Box<dyn Fn() + Send>,
    socket: Option<WebSocket<TcpStream>>,
    /// Increases over the thread's life, so every connection sees it grow.
    seq: u64,
    last_active_s: f64,
    retry_at_s: f64,
}

impl Worker {
    fn run(mut self, epoch: Instant) {
        // Ends when the app (the other owner) is gone; the socket's drop
        // then closes it, which the server takes as a release.
        while Arc::strong_count(&self.hold) > 1 {
            let now = epoch.elapsed().as_secs_f64();
            let (due, held) = {
                let mut h = self.hold.lock().unwrap_or_else(PoisonError::into_inner);
                (h.due(now), h.is_held())
            };
            match due {
                Some(Due::Send(v)) => self.send_target(v, now),
                Some(Due::Release) => {
                    self.send(&release_json());
                    self.last_active_s = now;
                }
                None => {}
            }
            if held {
                self.last_active_s = now;
            } else if self.socket.is_some() && now - self.last_active_s > CLOSE_IDLE_S {
                if let Some(mut ws) = self.socket.take() {
                    let _ = ws.close(None);
                    let _ = ws.flush();
                }
                self.update(|l| l.on_closed("closed after 3 s without the deadman"));
            }
            self.read_replies();
            std::thread::sleep(TICK);
        }
    }

    fn send_target(&mut self, v: [f64; 3], now: f64) {
        if self.socket.is_none() {
            if now < self.retry_at_s {
                return;
            }
            self.update(|l| l.socket = DriveSocket::Connecting);
            match super::native_ws::connect(&self.url, READ_TIMEOUT) {
                Ok(ws) => {
                    self.socket = Some(ws);
                    self.update(DriveLink::on_open);
                }
                Err(e) => {
                    self.retry_at_s = now + RETRY_S;
                    self.update(|l| l.on_closed(e));
                    return;
                }
            }
        }
        self.seq += 1;
        if self.send(&target_json(v, self.seq)) {
            self.update(|l| l.sent += 1);
        }
    }

    /// Sends `text` if the socket is open; a failed send ends it.
    fn send(&mut self, text: &str) -> bool {
        let Some(ws) = self.socket.as_mut() else {
            return false;
        };
        match ws.send(Message::text(text)) {
            Ok(()) => true,
            Err(e) => {
                self.socket = None;
                self.update(|l| l.on_closed(format!("connection lost: {e}")));
                false
            }
        }
    }

    fn read_replies(&mut self) {
        while let Some(ws) = self.socket.as_mut() {
            match ws.read() {
                Ok(Message::Text(text)) => {
                    let text = text.to_string();
                    self.update(|l| l.on_text(&text));
                }
                Ok(Message::Close(frame)) => {
                    let reason = frame.map_or_else(String::new, |f| {
                        format!("closed by the server ({}): {}", u16::from(f.code), f.reason)
                    });
                    self.socket = None;
                    self.update(|l| l.on_closed(reason));
                }
                Ok(_) => {}
                Err(tungstenite::Error::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    return;
                }
                Err(e) => {
                    self.socket = None;
                    self.update(|l| l.on_closed(format!("connection lost: {e}")));
                }
            }
        }
    }

    fn update(&self, f: impl FnOnce(&mut DriveLink)) {
        f(&mut self.link.lock().unwrap_or_else(PoisonError::into_inner));
        (self.wake)();
    }
}
