//! A value held by the operator and sent at a fixed rate whatever the
//! frame rate: the app renews the hold every frame; a
//! timer of the transport (a thread natively, an interval in the browser)
//! asks [`Hold::due`] every few milliseconds and sends what it returns.
//!
//! Two holds use it. The hand on the simulated object ([`Hold::hand`]),
//! posted to `POST /api/sim/hand` every 50 ms; the server lets go of a
//! hand not refreshed within `sim.hand_timeout_ms` (500 ms). The manual
//! drive's deadman ([`Hold::drive`]), sent on `/ws/drive` every 40 ms; the
//! server ends a drive not renewed within `drive.lease_ms` (150 ms).
//!
//! Either hold also ends here when the app stops renewing it for its
//! renew timeout (a frozen window, a tab in the background): a timer never
//! keeps pulling, or driving, for a UI that is gone. The end is sent once
//! ([`Due::Release`]).

/// The hand's force, as `POST /api/sim/hand` takes it.
use tandem_core::protocol::sim::HandRequest as HandForce;

/// What the timer should send now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Due<T> {
    /// The held value (once every send period).
    Send(T),
    /// The hold ended: say so once.
    Release,
}

impl Due<HandForce> {
    /// The force to post: a released hand posts zeros.
    #[must_use]
    pub fn force(self) -> HandForce {
        match self {
            Self::Send(f) => f,
            Self::Release => HandForce::default(),
        }
    }
}

/// The hand's send period (s): 20 Hz.
pub const HAND_PERIOD_S: f64 = 0.05;
/// A hand the app has not renewed for this long (s) is released.
pub const HAND_RENEW_TIMEOUT_S: f64 = 1.0;
/// The drive's send period (s): 25 Hz, within 20–50 Hz and
/// three messages inside the default 150 ms lease.
pub const DRIVE_PERIOD_S: f64 = 0.04;
/// A drive the app has not renewed for this long (s) is released: two
/// frames of the page under software WebGL on a busy 2-core machine
/// (~0.3 s each), so a frozen native window stops the robot within about
/// 0.6 s plus the server's lease even if the key-up is never seen. (In the
/// browser a frozen page also stops the interval, so the server's lease
/// ends the drive first; and a key-up or blur there releases at once,
/// without waiting for a frame: `web_drive.rs`.)
pub const DRIVE_RENEW_TIMEOUT_S: f64 = 0.6;

/// The hold's state, shared by the app (renewing) and the timer (sending).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hold<T> {
    period_s: f64,
    renew_timeout_s: f64,
    value: Option<T>,
    renewed_s: f64,
    last_sent_s: Option<f64>,
    /// A release is owed to the server.
    release_owed: bool,
}

/// The hand on the simulated object.
pub type HandHold = Hold<HandForce>;

impl Default for Hold<HandForce> {
    fn default() -> Self {
        Self::hand()
    }
}

impl Hold<HandForce> {
    /// The hand's hold: 20 Hz, released after 1 s without a renewal.
    #[must_use]
    pub fn hand() -> Self {
        Self::new(HAND_PERIOD_S, HAND_RENEW_TIMEOUT_S)
    }
}

impl Hold<[f64; 3]> {
    /// The drive's hold of a target `[v_x, v_y, ω]`: 25 Hz, released after
    /// 0.6 s without a renewal.
    #[must_use]
    pub fn drive() -> Self {
        Self::new(DRIVE_PERIOD_S, DRIVE_RENEW_TIMEOUT_S)
    }
}

impl<T: Copy> Hold<T> {
    /// A hold sending every `period_s`, ended after `renew_timeout_s`
    /// without a renewal.
    #[must_use]
    pub fn new(period_s: f64, renew_timeout_s: f64) -> Self {
        Self {
            period_s,
            renew_timeout_s,
            value: None,
            renewed_s: 0.0,
            last_sent_s: None,
            release_owed: false,
        }
    }

    /// The app's value now (`None`: let go), at its clock `now_s`.
    pub fn renew(&mut self, value: Option<T>, now_s: f64) {
        match value {
            Some(v) => {
                self.value = Some(v);
                self.renewed_s = now_s;
            }
            None if self.value.take().is_some() => self.release_owed = true,
            None => {}
        }
    }

    /// What to send now, if anything: the held value once every period
    /// (at once on a new hold), a release once after a let-go or an
    /// expired hold.
    pub fn due(&mut self, now_s: f64) -> Option<Due<T>> {
        if self.value.is_some() && now_s - self.renewed_s > self.renew_timeout_s {
            self.value = None;
            self.release_owed = true;
        }
        if self.release_owed {
            self.release_owed = false;
            self.last_sent_s = None;
            return Some(Due::Release);
        }
        let v = self.value?;
        if self
            .last_sent_s
            .is_some_and(|t| now_s - t < self.period_s - 1e-9)
        {
            return None;
        }
        self.last_sent_s = Some(now_s);
        Some(Due::Send(v))
    }

    /// The last [`Due::Send`] did not go out (the socket was still
    /// opening): the next [`due`](Self::due) sends again at once.
    pub fn unsent(&mut self) {
        self.last_sent_s = None;
    }

    /// Whether a value is held now.
    #[must_use]
    pub fn is_held(&self) -> bool {
        self.value.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pull(fx: f64) -> HandForce {
        HandForce {
            fx,
            fy: 0.0,
            tau: 0.0,
        }
    }

    /// A timer at 100 Hz against an app drawing 2 frames/s: the posts
    /// come every 50 ms, not once per frame.
    #[test]
    fn posts_at_the_send_rate_whatever_the_frame_rate() {
        let mut h = HandHold::default();
        let mut posts = Vec::new();
        for k in 0..200 {
            let t = f64::from(k) * 0.01;
            if k % 50 == 0 {
                h.renew(Some(pull(3.0)), t); // a frame every 0.5 s
            }
            if let Some(f) = h.due(t) {
                posts.push((t, f));
            }
        }
        assert_eq!(posts.len(), 40, "2 s at 20 Hz");
        for w in posts.windows(2) {
            assert!((w[1].0 - w[0].0 - HAND_PERIOD_S).abs() < 1e-6, "{w:?}");
        }
        assert!(posts.iter().all(|(_, f)| *f == Due::Send(pull(3.0))));
    }

    #[test]
    fn a_release_is_sent_once() {
        let mut h = HandHold::default();
        h.renew(Some(pull(3.0)), 0.0);
        assert_eq!(h.due(0.0), Some(Due::Send(pull(3.0))));
        h.renew(None, 0.02);
        assert_eq!(h.due(0.03), Some(Due::Release));
        assert_eq!(h.due(0.2), None);
        assert!(!h.is_held());
        h.renew(None, 0.3);
        assert_eq!(h.due(0.4), None, "nothing owed twice");
    }

    /// A UI that stops renewing (frozen, gone) loses the hold: a release
    /// once, then nothing.
    #[test]
    fn an_unrenewed_hold_expires() {
        for (mut h, timeout) in [
            (
                Hold::new(HAND_PERIOD_S, HAND_RENEW_TIMEOUT_S),
                HAND_RENEW_TIMEOUT_S,
            ),
            (Hold::drive(), DRIVE_RENEW_TIMEOUT_S),
        ] {
            h.renew(Some([5.0, 0.0, 0.0]), 0.0);
            let mut last = None;
            let mut t = 0.0;
            while t < 3.0 {
                if let Some(d) = h.due(t) {
                    last = Some((t, d));
                }
                t += 0.01;
            }
            let (when, what) = last.expect("sent");
            assert_eq!(what, Due::Release, "ends with a release");
            assert!(when > timeout && when < timeout + 0.02, "{when}");
        }
    }

    /// The drive sends at 25 Hz, and a target that did not go out is sent
    /// again at the timer's next look, not a period later.
    #[test]
    fn the_drive_sends_at_25_hz_and_resends_what_did_not_go_out() {
        let mut h = Hold::drive();
        let mut sent = 0;
        let mut t = 0.0;
        while t < 1.0 - 1e-9 {
            h.renew(Some([0.1, 0.0, 0.0]), t);
            if h.due(t).is_some() {
                sent += 1;
            }
            t += 0.005;
        }
        assert_eq!(sent, 25);
        h.unsent();
        assert_eq!(h.due(1.001), Some(Due::Send([0.1, 0.0, 0.0])));
    }
}
