//! The operator's hand on the simulated object, sent at a fixed rate
//! whatever the frame rate (issue 14): the app renews the hold every frame
//! with the drag's force; a timer of the transport (a thread natively, an
//! interval in the browser) asks [`HandHold::due`] every [`SEND_PERIOD_S`]
//! and posts what it returns to `POST /api/sim/hand`.
//!
//! The server lets go of a hand that is not refreshed within its hand
//! timeout (`sim.hand_timeout_ms`, 500 ms by default: ten send periods).
//! The hold also ends here when the app stops renewing it for
//! [`RENEW_TIMEOUT_S`] (a frozen window, a tab in the background): a timer
//! never keeps pulling for a UI that is gone.

use crate::api::HandForce;

/// Time between two posts while a hand is held (s).
pub const SEND_PERIOD_S: f64 = 0.05;
/// A hold the app has not renewed for this long (s) is released.
pub const RENEW_TIMEOUT_S: f64 = 1.0;

/// The hold's state, shared by the app (renewing) and the timer (sending).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandHold {
    force: Option<HandForce>,
    renewed_s: f64,
    last_sent_s: Option<f64>,
    /// A release (zeros) is owed to the server.
    release_owed: bool,
}

impl HandHold {
    /// The app's force now (`None`: not dragging), at its clock `now_s`.
    pub fn renew(&mut self, force: Option<HandForce>, now_s: f64) {
        match force {
            Some(f) => {
                self.force = Some(f);
                self.renewed_s = now_s;
            }
            None if self.force.take().is_some() => self.release_owed = true,
            None => {}
        }
    }

    /// What to post now, if anything: the held force once every
    /// [`SEND_PERIOD_S`], zeros once after a release or an expired hold.
    pub fn due(&mut self, now_s: f64) -> Option<HandForce> {
        if self.force.is_some() && now_s - self.renewed_s > RENEW_TIMEOUT_S {
            self.force = None;
            self.release_owed = true;
        }
        if self.release_owed {
            self.release_owed = false;
            self.last_sent_s = None;
            return Some(HandForce::default());
        }
        let f = self.force?;
        if self
            .last_sent_s
            .is_some_and(|t| now_s - t < SEND_PERIOD_S - 1e-9)
        {
            return None;
        }
        self.last_sent_s = Some(now_s);
        Some(f)
    }

    /// Whether a force is held now.
    #[must_use]
    pub fn is_held(&self) -> bool {
        self.force.is_some()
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
            assert!((w[1].0 - w[0].0 - SEND_PERIOD_S).abs() < 1e-6, "{w:?}");
        }
        assert!(posts.iter().all(|(_, f)| *f == pull(3.0)));
    }

    #[test]
    fn a_release_posts_zeros_once() {
        let mut h = HandHold::default();
        h.renew(Some(pull(3.0)), 0.0);
        assert_eq!(h.due(0.0), Some(pull(3.0)));
        h.renew(None, 0.02);
        assert_eq!(h.due(0.03), Some(HandForce::default()));
        assert_eq!(h.due(0.2), None);
        assert!(!h.is_held());
        h.renew(None, 0.3);
        assert_eq!(h.due(0.4), None, "nothing owed twice");
    }

    /// A UI that stops renewing (frozen, gone) loses the hold: zeros once,
    /// then nothing.
    #[test]
    fn an_unrenewed_hold_expires() {
        let mut h = HandHold::default();
        h.renew(Some(pull(5.0)), 0.0);
        let mut last = None;
        let mut t = 0.0;
        while t < 3.0 {
            if let Some(f) = h.due(t) {
                last = Some((t, f));
            }
            t += 0.05;
        }
        let (when, what) = last.expect("posted");
        assert_eq!(what, HandForce::default(), "ends with a release");
        assert!(
            when > RENEW_TIMEOUT_S && when < RENEW_TIMEOUT_S + 0.1,
            "{when}"
        );
    }
}
