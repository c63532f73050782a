//! The tick schedule on the absolute 2 ms grid (DESIGN §2): given when a
//! tick actually woke, which grid point it serves, how many periods it
//! skipped and the dt it integrates over. Missed periods are skipped and
//! counted, never made up in a burst.

/// The plan for one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickPlan {
    /// Grid index k served: t_k = k · period.
    pub index: u64,
    /// Wake time minus the deadline slept for (ns).
    pub lateness_ns: u64,
    /// Whole periods skipped (0 on time).
    pub skipped: u64,
    /// Real time since the previous tick's wake-up (ns), the first tick's
    /// one period; capped at the maximum.
    pub dt_ns: u64,
    /// Whether dt was capped.
    pub dt_capped: bool,
    /// Time since the previous tick's wake-up, uncapped (None first).
    pub period_ns: Option<u64>,
}

/// Deadline bookkeeping of the control loop. Times are nanoseconds on a
/// monotonic clock; the grid starts at `epoch_ns`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickSchedule {
    period_ns: u64,
    max_dt_ns: u64,
    epoch_ns: u64,
    next_index: u64,
    last_wake_ns: Option<u64>,
}

impl TickSchedule {
    /// A schedule whose first deadline is `epoch_ns` (period and cap > 0).
    #[must_use]
    pub fn new(epoch_ns: u64, period_ns: u64, max_dt_ns: u64) -> Self {
        let period_ns = period_ns.max(1);
        Self {
            period_ns,
            max_dt_ns: max_dt_ns.max(period_ns),
            epoch_ns,
            next_index: 0,
            last_wake_ns: None,
        }
    }

    /// The grid period (ns).
    #[must_use]
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// The monotonic time of grid point 0 (ns).
    #[must_use]
    pub fn epoch_ns(&self) -> u64 {
        self.epoch_ns
    }

    /// The absolute time (ns) the loop should wake at next.
    #[must_use]
    pub fn next_deadline_ns(&self) -> u64 {
        self.epoch_ns + self.next_index * self.period_ns
    }

    /// Plans the tick that woke at `now_ns` (after sleeping for
    /// [`Self::next_deadline_ns`]) and moves the deadline on past `now_ns`.
    /// A wake-up m whole periods late serves grid point k + m: the m points
    /// in between are skipped.
    pub fn on_wake(&mut self, now_ns: u64) -> TickPlan {
        let deadline = self.next_deadline_ns();
        let lateness_ns = now_ns.saturating_sub(deadline);
        let skipped = lateness_ns / self.period_ns;
        let index = self.next_index + skipped;
        self.next_index = index + 1;
        let period_ns = self.last_wake_ns.map(|w| now_ns.saturating_sub(w));
        self.last_wake_ns = Some(now_ns);
        let raw_dt = period_ns.unwrap_or(self.period_ns).max(1);
        TickPlan {
            index,
            lateness_ns,
            skipped,
            dt_ns: raw_dt.min(self.max_dt_ns),
            dt_capped: raw_dt > self.max_dt_ns,
            period_ns,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: u64 = 2_000_000;

    #[test]
    fn on_time_ticks_walk_the_grid() {
        let mut s = TickSchedule::new(1_000, P, 50_000_000);
        assert_eq!(s.next_deadline_ns(), 1_000);
        let a = s.on_wake(1_100);
        assert_eq!((a.index, a.lateness_ns, a.skipped, a.dt_ns), (0, 100, 0, P));
        assert_eq!(a.period_ns, None);
        assert_eq!(s.next_deadline_ns(), 1_000 + P);
        let b = s.on_wake(1_000 + P + 50);
        assert_eq!((b.index, b.lateness_ns, b.skipped), (1, 50, 0));
        assert_eq!(b.dt_ns, P - 50);
    }

    #[test]
    fn late_wake_skips_and_integrates_real_time() {
        let mut s = TickSchedule::new(0, P, 50_000_000);
        s.on_wake(0);
        // Deadline 2 ms; woke at 9.3 ms: 3 whole periods (2, 4, 6 ms) lost.
        let t = s.on_wake(9_300_000);
        assert_eq!(t.lateness_ns, 7_300_000);
        assert_eq!(t.skipped, 3);
        assert_eq!(t.index, 4, "serves the 8 ms grid point");
        assert_eq!(t.dt_ns, 9_300_000);
        assert_eq!(s.next_deadline_ns(), 10_000_000, "no burst: next is 10 ms");
        let c = s.on_wake(80_000_000);
        assert!(c.dt_capped);
        assert_eq!(c.dt_ns, 50_000_000);
        assert_eq!(c.period_ns, Some(70_700_000));
    }
}
