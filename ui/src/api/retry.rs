//! Reconnect pacing: exponential back-off from 0.25 s to 4 s, reset by a
//! connection that opened. Pure, so both transports share it and tests can
//! check it without a clock.

/// Delay before the next connection attempt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backoff {
    next_s: f64,
    attempt: u32,
}

impl Default for Backoff {
    fn default() -> Self {
        Self {
            next_s: Self::FIRST_S,
            attempt: 0,
        }
    }
}

impl Backoff {
    const FIRST_S: f64 = 0.25;
    const MAX_S: f64 = 4.0;

    /// Counts a failed or closed connection; returns the delay to wait.
    pub fn failed(&mut self) -> f64 {
        let delay = self.next_s;
        self.next_s = (self.next_s * 2.0).min(Self::MAX_S);
        delay
    }

    /// Counts the start of an attempt; returns its number since the last
    /// success (from 1).
    pub fn attempting(&mut self) -> u32 {
        self.attempt += 1;
        self.attempt
    }

    /// A connection opened: start again from the shortest delay.
    pub fn succeeded(&mut self) {
        *self = Self::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn doubles_to_a_cap_and_resets() {
        let mut b = Backoff::default();
        assert_eq!(b.attempting(), 1);
        let delays: Vec<f64> = (0..7).map(|_| b.failed()).collect();
        assert_eq!(delays, [0.25, 0.5, 1.0, 2.0, 4.0, 4.0, 4.0]);
        assert_eq!(b.attempting(), 2);
        b.succeeded();
        assert_eq!(b.attempting(), 1);
        assert!((b.failed() - 0.25).abs() < 1e-12);
    }
}
