//! A DDS robot link's stop duty as a pure state machine (the Go2's and a
//! ROS 2 base's): given the loop's newest command (if one came since the
//! last poll), the panic hook's force flag and the time, what the link's
//! thread publishes now. A robot's own timeout is never relied on (what a
//! Go2 does when Moves stop is not documented, and a base driver's
//! command timeout is its own setting): every stop is sent at once on
//! entering it (the Go2: StopMove and a zero Move; a base: a zero Twist)
//! and repeated while it lasts, and the loop's silence is a stop of its
//! own.

use std::time::{Duration, Instant};

/// How long the link's thread waits for the loop's next command before it
/// stops the robot itself (ten 2 ms ticks).
pub const WATCHDOG: Duration = Duration::from_millis(20);

/// One tick's command to a DDS robot link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkCommand {
    /// Walk at [v_x m/s, v_y m/s, ω rad/s] in {B} (clamped by the link).
    Move([f64; 3]),
    /// Stand still.
    Stop,
}

/// While stopped, StopMove again this often.
pub const STOP_REPEAT: Duration = Duration::from_secs(1);
/// While stopped, a zero Move this often.
pub const ZERO_MOVE_REPEAT: Duration = Duration::from_millis(100);

/// What to publish on this poll.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Actions {
    /// A StopMove (the Go2's verb; a base sends a zero Twist).
    pub stop_move: bool,
    /// A zero Move (a base: a zero Twist).
    pub zero_move: bool,
    /// A Move at this velocity.
    pub walk: Option<[f64; 3]>,
    /// This stop is the watchdog's: the loop's commands stopped coming.
    pub watchdog: bool,
}

impl Actions {
    fn stop() -> Self {
        Self {
            stop_move: true,
            zero_move: true,
            ..Self::default()
        }
    }
}

/// The duty's state.
#[derive(Debug, Clone, PartialEq)]
pub struct StopDuty {
    last_command_at: Option<Instant>,
    /// Stopped since: when StopMove and the zero Move were last sent.
    stopped: Option<(Instant, Instant)>,
    forced_done: bool,
}

impl StopDuty {
    /// Stopped from `now`: the link opens with a stop already sent.
    #[must_use]
    pub fn new(now: Instant) -> Self {
        Self {
            last_command_at: None,
            stopped: Some((now, now)),
            forced_done: false,
        }
    }

    /// One poll: `newest` is the loop's newest command since the last
    /// poll (`None`: none came), `forced` the panic hook's flag.
    pub fn poll(&mut self, now: Instant, newest: Option<LinkCommand>, forced: bool) -> Actions {
        if newest.is_some() {
            self.last_command_at = Some(now);
        }
        if forced {
            if self.forced_done {
                return self.repeat(now);
            }
            // At once, stopped or not: the panic hook waits for this one.
            self.forced_done = true;
            self.stopped = Some((now, now));
            return Actions::stop();
        }
        let silent = self
            .last_command_at
            .is_none_or(|t| now.duration_since(t) > WATCHDOG);
        match newest {
            Some(LinkCommand::Move(v)) => {
                self.stopped = None;
                Actions {
                    walk: Some(v),
                    ..Actions::default()
                }
            }
            Some(LinkCommand::Stop) => self.enter_or_repeat(now, false),
            None if silent => self.enter_or_repeat(now, self.last_command_at.is_some()),
            None => Actions::default(),
        }
    }

    /// Whether a forced stop has been sent.
    #[must_use]
    pub fn forced_sent(&self) -> bool {
        self.forced_done
    }

    fn enter_or_repeat(&mut self, now: Instant, watchdog: bool) -> Actions {
        if self.stopped.is_none() {
            self.stopped = Some((now, now));
            return Actions {
                watchdog,
                ..Actions::stop()
            };
        }
        self.repeat(now)
    }

    fn repeat(&mut self, now: Instant) -> Actions {
        let Some((stop_at, zero_at)) = &mut self.stopped else {
            return Actions::default();
        };
        let mut a = Actions::default();
        if now.duration_since(*stop_at) >= STOP_REPEAT {
            a.stop_move = true;
            *stop_at = now;
        }
        if now.duration_since(*zero_at) >= ZERO_MOVE_REPEAT {
            a.zero_move = true;
            *zero_at = now;
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WALK: LinkCommand = LinkCommand::Move([0.3, 0.0, 0.1]);

    fn ms(t0: Instant, n: u64) -> Instant {
        t0 + Duration::from_millis(n)
    }

    #[test]
    fn walks_each_command_and_stops_once_then_repeats() {
        let t0 = Instant::now();
        let mut d = StopDuty::new(t0);
        assert_eq!(
            d.poll(ms(t0, 2), Some(WALK), false).walk,
            Some([0.3, 0.0, 0.1])
        );
        assert_eq!(
            d.poll(ms(t0, 3), None, false),
            Actions::default(),
            "between ticks"
        );
        let stop = d.poll(ms(t0, 4), Some(LinkCommand::Stop), false);
        assert!(
            stop.stop_move && stop.zero_move && !stop.watchdog,
            "{stop:?}"
        );
        let held = d.poll(ms(t0, 6), Some(LinkCommand::Stop), false);
        assert_eq!(held, Actions::default(), "sent once on entering");
        let zero = d.poll(ms(t0, 105), Some(LinkCommand::Stop), false);
        assert!(zero.zero_move && !zero.stop_move, "{zero:?}");
        let again = d.poll(ms(t0, 1005), Some(LinkCommand::Stop), false);
        assert!(again.stop_move, "StopMove every second: {again:?}");
    }

    #[test]
    fn the_loops_silence_is_a_stop_of_its_own() {
        let t0 = Instant::now();
        let mut d = StopDuty::new(t0);
        let _ = d.poll(ms(t0, 2), Some(WALK), false);
        assert_eq!(
            d.poll(ms(t0, 20), None, false),
            Actions::default(),
            "within 20 ms"
        );
        let w = d.poll(ms(t0, 23), None, false);
        assert!(w.stop_move && w.zero_move && w.watchdog, "{w:?}");
        let later = d.poll(ms(t0, 24), None, false);
        assert!(!later.stop_move && !later.watchdog, "once: {later:?}");
        let resumed = d.poll(ms(t0, 30), Some(WALK), false);
        assert!(resumed.walk.is_some(), "the loop back: it walks again");
    }

    #[test]
    fn a_forced_stop_is_sent_at_once_even_when_stopped_and_never_walks() {
        let t0 = Instant::now();
        let mut d = StopDuty::new(t0);
        let _ = d.poll(ms(t0, 2), Some(LinkCommand::Stop), false);
        assert!(!d.forced_sent());
        let f = d.poll(ms(t0, 3), Some(WALK), true);
        assert!(f.stop_move && f.zero_move && f.walk.is_none(), "{f:?}");
        assert!(d.forced_sent());
        for n in 4..2000 {
            assert!(
                d.poll(ms(t0, n), Some(WALK), true).walk.is_none(),
                "walked at {n} ms"
            );
        }
    }
}
