//! How often each topic is published, out of the loop's 500 Hz: a topic
//! is due on the first record at or after its next tick, so a lagging
//! reader of the broadcast (which loses records) or a skipped period
//! delays a sample rather than dropping the topic's rhythm.

/// The measured wrench (Hz).
pub const WRENCH_HZ: f64 = 100.0;
/// The commanded velocity (Hz).
pub const CMD_VEL_HZ: f64 = 100.0;
/// The frames on `/tf` (Hz), as the Foxglove port's.
pub const TF_HZ: f64 = 50.0;
/// The whole record (Hz).
pub const TELEMETRY_HZ: f64 = 50.0;
/// The diagnostics (Hz), the `diagnostic_updater` convention; a change of
/// mode, fault or e-stop publishes at once besides.
pub const DIAGNOSTICS_HZ: f64 = 1.0;
/// The fewest ticks between two diagnostics a change publishes (a fault
/// that flickers publishes at most 50 Hz at 2 ms).
pub const DIAGNOSTICS_MIN_TICKS: u64 = 10;

/// Ticks between two samples of a topic at `hz` on a loop of period
/// `period_s`: at least 1.
#[must_use]
pub fn every_ticks(hz: f64, period_s: f64) -> u64 {
    let ticks = (1.0 / (hz * period_s)).round();
    if ticks.is_finite() && ticks >= 1.0 {
        // Finite and ≥ 1, and far below 2⁵³ for any rate the table holds.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let t = ticks as u64;
        t
    } else {
        1
    }
}

/// One topic's rhythm.
#[derive(Debug, Clone, Copy)]
pub struct Decimator {
    every: u64,
    next: u64,
}

impl Decimator {
    /// A topic due every `every` ticks, first at the first record.
    #[must_use]
    pub fn new(every: u64) -> Self {
        Self {
            every: every.max(1),
            next: 0,
        }
    }

    /// Whether the record of tick `seq` is due; if so the next is
    /// `every` ticks on.
    pub fn due(&mut self, seq: u64) -> bool {
        if seq < self.next {
            return false;
        }
        self.next = seq + self.every;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_become_ticks_of_the_loop() {
        assert_eq!(every_ticks(WRENCH_HZ, 0.002), 5);
        assert_eq!(every_ticks(TF_HZ, 0.002), 10);
        assert_eq!(every_ticks(DIAGNOSTICS_HZ, 0.002), 500);
        assert_eq!(every_ticks(1000.0, 0.002), 1);
        assert_eq!(every_ticks(0.0, 0.002), 1);
    }

    #[test]
    fn a_gap_delays_the_next_sample_but_keeps_the_rate() {
        let mut d = Decimator::new(5);
        let due: Vec<u64> = (0..20).filter(|s| d.due(*s)).collect();
        assert_eq!(due, [0, 5, 10, 15]);
        let mut d = Decimator::new(5);
        // Records 1..=6 lost: 7 is due, then 12.
        let due: Vec<u64> = [0, 7, 8, 9, 10, 11, 12]
            .into_iter()
            .filter(|s| d.due(*s))
            .collect();
        assert_eq!(due, [0, 7, 12]);
    }
}
