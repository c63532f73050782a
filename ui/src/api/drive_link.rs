//! The console's side of `/ws/drive`, shared by the native and
//! the browser transports: the messages it sends and what it knows of the
//! connection, for the Drive panel.
//!
//! A transport (a thread natively, a Web Worker in the page) opens the socket when the deadman is first held, sends the
//! held target every [`crate::model::hold::DRIVE_PERIOD_S`] with a `seq`
//! that increases over its whole life, sends `{"released": true}` once
//! when the deadman is let go, and closes the socket after
//! [`CLOSE_IDLE_S`] without a hold, so that another console may take the
//! drive.

use tandem_core::protocol::drive::DriveReply;
#[cfg(not(target_arch = "wasm32"))]
use tandem_core::protocol::drive::{DriveRelease, DriveTarget};

// The native transport's; `js/drive_worker.js` keeps the same figures.
/// A socket with no hold for this long (s) is closed.
#[cfg(not(target_arch = "wasm32"))]
pub const CLOSE_IDLE_S: f64 = 3.0;
/// Seconds between two attempts to open the socket while a hold waits.
#[cfg(not(target_arch = "wasm32"))]
pub const RETRY_S: f64 = 1.0;

/// The socket, as far as the console knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DriveSocket {
    /// No connection (none needed, or the last one ended).
    #[default]
    Closed,
    /// Opening.
    Connecting,
    /// Open; targets go out.
    Open,
}

/// The limits the server said a target must keep (its hello).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveHello {
    /// |v_x|, |v_y| at most (m/s).
    pub v_max_xy: f64,
    /// |ω| at most (rad/s).
    pub omega_max: f64,
    /// The server's lease (ms).
    pub lease_ms: u64,
}

/// What the console knows of its drive connection.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DriveLink {
    /// The socket.
    pub socket: DriveSocket,
    /// The server's limits, from the hello of the open connection.
    pub hello: Option<DriveHello>,
    /// Targets sent since the console started.
    pub sent: u64,
    /// The server's newest refusal of a message, in words.
    pub refusal: Option<String>,
    /// Why the last connection ended or could not open.
    pub closed: Option<String>,
}

impl DriveLink {
    /// A text message from the server.
    pub fn on_text(&mut self, text: &str) {
        match serde_json::from_str::<DriveReply>(text) {
            Ok(DriveReply::Hello {
                v_max_xy,
                omega_max,
                lease_ms,
            }) => {
                self.hello = Some(DriveHello {
                    v_max_xy,
                    omega_max,
                    lease_ms,
                });
            }
            Ok(DriveReply::Refused { error, field }) => {
                self.refusal = Some(match field {
                    Some(f) => format!("{f}: {error}"),
                    None => error,
                });
            }
            Err(_) => {}
        }
    }

    /// The connection opened.
    pub fn on_open(&mut self) {
        self.socket = DriveSocket::Open;
        self.closed = None;
        self.refusal = None;
    }

    /// The connection ended (or never opened) for `reason`. One that ends
    /// before the server's hello was refused at once: most likely another
    /// console holds the drive.
    pub fn on_closed(&mut self, reason: impl Into<String>) {
        let reason = reason.into();
        self.closed = Some(match (reason.is_empty(), self.hello.is_some()) {
            (false, _) => reason,
            (true, false) if self.socket == DriveSocket::Open => {
                "the server closed the drive at once (another console may hold it)".to_owned()
            }
            (true, _) => "the server closed the drive connection".to_owned(),
        });
        self.socket = DriveSocket::Closed;
        self.hello = None;
    }
}

/// The target message, `{"vx","vy","wz","seq"}` (the worker writes the
/// same in JavaScript).
#[cfg(not(target_arch = "wasm32"))]
#[must_use]
pub fn target_json(v: [f64; 3], seq: u64) -> String {
    serde_json::to_string(&DriveTarget {
        vx: v[0],
        vy: v[1],
        wz: v[2],
        seq,
    })
    .unwrap_or_default()
}

/// The release message, `{"released": true}`.
#[cfg(not(target_arch = "wasm32"))]
#[must_use]
pub fn release_json() -> String {
    serde_json::to_string(&DriveRelease { released: true }).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::protocol::drive::{DriveRelease, DriveTarget};

    /// The console's messages are the protocol's, parsed back by the same
    /// types the server reads them with.
    #[test]
    fn messages_round_trip_through_the_protocol_types() {
        let t: DriveTarget = serde_json::from_str(&target_json([0.1, -0.2, 0.3], 7)).unwrap();
        assert_eq!((t.vx, t.vy, t.wz, t.seq), (0.1, -0.2, 0.3, 7));
        let r: DriveRelease = serde_json::from_str(&release_json()).unwrap();
        assert!(r.released);
    }

    #[test]
    fn the_link_keeps_the_hello_the_refusal_and_why_it_closed() {
        let mut l = DriveLink::default();
        l.on_open();
        l.on_text(r#"{"type":"hello","v_max_xy":0.3,"omega_max":0.6,"lease_ms":150}"#);
        assert_eq!(l.hello.map(|h| h.lease_ms), Some(150));
        l.on_text(r#"{"type":"refused","error":"must be finite","field":"vx"}"#);
        assert_eq!(l.refusal.as_deref(), Some("vx: must be finite"));
        l.on_closed("idle");
        assert_eq!(
            (l.socket, l.hello, l.closed.as_deref()),
            (DriveSocket::Closed, None, Some("idle"))
        );
        // Closed before any hello, with no reason given: refused.
        l.on_open();
        l.on_closed("");
        assert!(
            l.closed.as_deref().unwrap().contains("another console"),
            "{l:?}"
        );
    }
}
