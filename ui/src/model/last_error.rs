//! The last failed command, as the banner's reserved line shows it: for
//! [`MESSAGE_S`] from when it appeared, so a refusal is read and then gets
//! out of the way (the top bar's probe keeps it until a success clears it).

/// A message stays this long (s) after it was set.
pub const MESSAGE_S: f64 = 10.0;

/// The message and when it appeared.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LastError {
    /// The message, until a later success clears it.
    pub text: Option<String>,
    /// `text` as last stamped, and when (app time).
    seen: (Option<String>, f64),
}

impl LastError {
    /// Stamps a new `text` with the time it appeared, app time `now_s`
    /// (once a frame).
    pub fn stamp(&mut self, now_s: f64) {
        if self.seen.0 != self.text {
            self.seen = (self.text.clone(), now_s);
        }
    }

    /// Whether `text` was set within the last [`MESSAGE_S`] at app time
    /// `now_s`.
    #[must_use]
    pub fn is_fresh(&self, now_s: f64) -> bool {
        self.text.is_some() && self.seen.0 == self.text && now_s - self.seen.1 < MESSAGE_S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_is_fresh_for_its_time_from_when_it_appeared() {
        let mut e = LastError::default();
        e.stamp(0.0);
        assert!(!e.is_fresh(0.0), "nothing to show");
        e.text = Some("start failed".into());
        assert!(!e.is_fresh(1.0), "not stamped yet");
        e.stamp(1.0);
        e.stamp(5.0);
        assert!(
            e.is_fresh(1.0 + MESSAGE_S - 0.1),
            "stamped once, when it came"
        );
        assert!(!e.is_fresh(1.0 + MESSAGE_S));
        e.text = Some("stop failed".into());
        e.stamp(20.0);
        assert!(e.is_fresh(25.0), "a new message starts over");
    }
}
