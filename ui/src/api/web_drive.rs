//! The drive's transport in the browser (issue 16): a `setInterval` every
//! 5 ms asks the shared drive [`Hold`] what is due and sends it on
//! `/ws/drive` through ewebsock, so the targets keep their rate between
//! frames. The socket opens on the first hold (a target due before it is
//! open is sent as soon as it is, [`Hold::unsent`]), and closes after
//! [`CLOSE_IDLE_S`] without a hold so another console may take the drive.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen::closure::Closure;
use web_time::Instant;

use super::Endpoint;
use super::drive_link::{CLOSE_IDLE_S, DriveLink, DriveSocket, RETRY_S, release_json, target_json};
use crate::model::hold::{Due, Hold};

/// The interval's state.
struct Wire {
    url: String,
    hold: Hold<[f64; 3]>,
    link: DriveLink,
    socket: Option<(ewebsock::WsSender, ewebsock::WsReceiver)>,
    seq: u64,
    last_active_s: f64,
    retry_at_s: f64,
}

/// The app's end: renews the hold; the interval lives as long as it does.
pub struct WebDrive {
    wire: Rc<RefCell<Wire>>,
    epoch: Instant,
    interval: Option<(i32, Closure<dyn FnMut()>)>,
}

impl std::fmt::Debug for WebDrive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebDrive").finish_non_exhaustive()
    }
}

impl WebDrive {
    /// Starts the interval. Without a window (not in a page) nothing is
    /// ever sent.
    pub fn start(endpoint: &Endpoint) -> Self {
        let epoch = Instant::now();
        let wire = Rc::new(RefCell::new(Wire {
            url: endpoint.drive_url(),
            hold: Hold::drive(),
            link: DriveLink::default(),
            socket: None,
            seq: 0,
            last_active_s: 0.0,
            retry_at_s: 0.0,
        }));
        let shared = Rc::clone(&wire);
        let tick = Closure::<dyn FnMut()>::new(move || {
            shared.borrow_mut().tick(epoch.elapsed().as_secs_f64());
        });
        let interval = web_sys::window().and_then(|w| {
            w.set_interval_with_callback_and_timeout_and_arguments_0(
                tick.as_ref().unchecked_ref(),
                5,
            )
            .ok()
        });
        Self {
            wire,
            epoch,
            interval: interval.map(|id| (id, tick)),
        }
    }

    /// Renews (or lets go of) the deadman's target now.
    pub fn renew(&self, target: Option<[f64; 3]>) {
        let now = self.epoch.elapsed().as_secs_f64();
        let mut w = self.wire.borrow_mut();
        w.hold.renew(target, now);
        // A press goes out now, not at the interval's next turn.
        if target.is_some() {
            w.tick(now);
        }
    }

    /// What the page knows of the connection.
    #[must_use]
    pub fn link(&self) -> DriveLink {
        self.wire.borrow().link.clone()
    }
}

impl Wire {
    fn tick(&mut self, now: f64) {
        self.read_events();
        let held = self.hold.is_held();
        match self.hold.due(now) {
            Some(Due::Send(v)) => {
                if self.link.socket == DriveSocket::Open {
                    self.seq += 1;
                    if let Some((tx, _)) = self.socket.as_mut() {
                        tx.send(ewebsock::WsMessage::Text(target_json(v, self.seq)));
                        self.link.sent += 1;
                    }
                } else {
                    // Not open yet: open it, and send this target once it is.
                    self.hold.unsent();
                    self.open(now);
                }
            }
            Some(Due::Release) => {
                if let (Some((tx, _)), DriveSocket::Open) = (self.socket.as_mut(), self.link.socket)
                {
                    tx.send(ewebsock::WsMessage::Text(release_json()));
                }
                self.last_active_s = now;
            }
            None => {}
        }
        if held {
            self.last_active_s = now;
        } else if self.socket.is_some() && now - self.last_active_s > CLOSE_IDLE_S {
            // Dropping ewebsock's sender closes the socket.
            self.socket = None;
            self.link.on_closed("closed after 3 s without the deadman");
        }
    }

    fn open(&mut self, now: f64) {
        if self.socket.is_some() || now < self.retry_at_s {
            return;
        }
        self.retry_at_s = now + RETRY_S;
        match ewebsock::connect(&self.url, ewebsock::Options::default()) {
            Ok(pair) => {
                self.socket = Some(pair);
                self.link.socket = DriveSocket::Connecting;
            }
            Err(e) => self
                .link
                .on_closed(format!("cannot open the drive socket: {e}")),
        }
    }

    fn read_events(&mut self) {
        while let Some(event) = self.socket.as_ref().and_then(|(_, rx)| rx.try_recv()) {
            match event {
                ewebsock::WsEvent::Opened => self.link.on_open(),
                ewebsock::WsEvent::Message(ewebsock::WsMessage::Text(text)) => {
                    self.link.on_text(&text);
                }
                ewebsock::WsEvent::Message(_) => {}
                ewebsock::WsEvent::Error(e) => {
                    self.socket = None;
                    self.link.on_closed(format!("connection lost: {e}"));
                }
                ewebsock::WsEvent::Closed => {
                    self.socket = None;
                    self.link.on_closed("");
                }
            }
        }
    }
}

impl Drop for WebDrive {
    fn drop(&mut self) {
        if let (Some((id, _)), Some(w)) = (&self.interval, web_sys::window()) {
            w.clear_interval_with_handle(*id);
        }
    }
}
