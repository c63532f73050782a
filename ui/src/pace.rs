//! Pacing the page's frames so that the browser's main thread keeps time
//! for the telemetry socket.
//!
//! Under software WebGL a frame blocks the page's main thread well past
//! the app's own code: the compositor reads the canvas back and waits for
//! the GPU process to rasterise it (~100 ms on two busy cores). Asked to
//! repaint at once on every socket message (50 a second), the page ran
//! frame after frame and the socket's messages waited behind them: the
//! newest record a frame drew was ~300–400 ms old when drawn, and with the
//! old painter seconds (`tandem-dev bench ui`, docs/dashboard.md). A frame
//! capped just below the achievable rate drew records ~40–60 ms old at the
//! same frame rate.
//!
//! So after each frame the page leaves the main thread idle for a share of
//! what the frame cost: the cost is measured from the frame's start to the
//! first socket message handled after it (the main thread runs nothing in
//! between), and the next frame comes no sooner than [`IDLE_SHARE`] of
//! that cost after it. Where frames are cheap (a GPU) the gap is a few
//! milliseconds and the app's own 30 frames/s policy rules.

/// The idle time left after a frame, as a share of what it cost: a tenth
/// since the page asks for `batch_ms=10` (a quarter before; with five
/// times fewer socket messages a tenth drew ~10 % more frames at the same
/// staleness, docs/dashboard.md).
pub const IDLE_SHARE: f64 = 0.1;

/// The frame cost no frame is assumed to exceed (s): a stall (a hidden
/// tab, a debugger) must not push the next frame out for long.
const MAX_COST_S: f64 = 1.0;

/// The pacing state; times are seconds on any one clock.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pacer {
    /// When the frame whose end is not yet seen started.
    open_frame: Option<f64>,
    /// What the last measured frame cost (s).
    cost_s: f64,
    /// The earliest time for the next frame.
    next_s: f64,
}

impl Pacer {
    /// A frame starts at `now`.
    pub fn frame_started(&mut self, now: f64) {
        self.open_frame = Some(now);
    }

    /// The main thread handles something else (a socket message) at `now`:
    /// a frame still open ended by then. Returns how long the repaint this
    /// message asks for should wait (s).
    pub fn woken(&mut self, now: f64) -> f64 {
        if let Some(start) = self.open_frame.take() {
            self.cost_s = (now - start).clamp(0.0, MAX_COST_S);
            self.next_s = now + IDLE_SHARE * self.cost_s;
        }
        (self.next_s - now).max(0.0)
    }

    /// The shortest wait from a frame's start to the next frame (s): the
    /// last frame's cost plus the idle share.
    #[must_use]
    pub fn floor_s(&self) -> f64 {
        self.cost_s * (1.0 + IDLE_SHARE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_frame_is_followed_by_idle_time_a_fast_one_hardly() {
        let k = IDLE_SHARE;
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        let mut p = Pacer::default();
        assert!(close(p.woken(0.0), 0.0), "no frame yet: repaint now");
        // A 100 ms frame: the first message after it sees it end…
        p.frame_started(1.0);
        let wait = p.woken(1.1);
        assert!(close(wait, 0.1 * k), "{wait}");
        // …later messages wait for the same moment, then not at all.
        assert!(close(p.woken(1.1 + 0.05 * k), 0.05 * k));
        assert!(close(p.woken(1.1 + 0.1 * k), 0.0));
        assert!(close(p.floor_s(), 0.1 * (1.0 + k)));
        // A 5 ms frame leaves a few milliseconds at most.
        p.frame_started(2.0);
        assert!(close(p.woken(2.005), 0.005 * k));
        assert!(close(p.floor_s(), 0.005 * (1.0 + k)));
        // A stall counts as at most a second.
        p.frame_started(3.0);
        assert!(close(p.woken(13.0), k));
    }
}
