//! Statistics of the 2 ms control loop: fixed-size log-linear histograms of
//! wake-up lateness, tick-to-tick period and tick work time, and counters of
//! missed periods. Recording is O(1), never allocates and never fails, so
//! the control thread can call it every tick; quantiles are read from a
//! [`LoopStatsSnapshot`] it publishes now and then.

use serde::{Deserialize, Serialize};

/// Sub-bucket bits: each power of two is split into 2^5 = 32 buckets, so a
/// reported quantile is within 1/32 ≈ 3 % of the true value.
const SUB_BITS: u32 = 5;
const SUB: usize = 1 << SUB_BITS;
/// Buckets for the whole u64 range: 32 exact ones, then 32 per octave.
const BUCKETS: usize = SUB + (64 - SUB_BITS as usize) * SUB;

/// A histogram of nanosecond durations with ~3 % resolution over the whole
/// u64 range (HDR-style log-linear buckets). 15 KiB, inline: box it once.
#[derive(Debug, Clone, PartialEq)]
pub struct DurationHistogram {
    counts: [u64; BUCKETS],
    total: u64,
    max_ns: u64,
    min_ns: u64,
}

impl Default for DurationHistogram {
    fn default() -> Self {
        Self {
            counts: [0; BUCKETS],
            total: 0,
            max_ns: 0,
            min_ns: u64::MAX,
        }
    }
}

fn bucket_of(ns: u64) -> usize {
    if ns < SUB as u64 {
        return ns as usize;
    }
    let octave = 63 - ns.leading_zeros(); // ≥ SUB_BITS
    let shift = octave - SUB_BITS;
    let mantissa = ((ns >> shift) as usize) & (SUB - 1);
    SUB + shift as usize * SUB + mantissa
}

/// The largest value that falls in bucket `i`.
fn bucket_upper(i: usize) -> u64 {
    if i < SUB {
        return i as u64;
    }
    let shift = ((i - SUB) / SUB) as u32;
    let mantissa = ((i - SUB) % SUB) as u64;
    let lower = (SUB as u64 + mantissa) << shift;
    lower + ((1u64 << shift) - 1)
}

impl DurationHistogram {
    /// Counts one duration.
    pub fn record(&mut self, ns: u64) {
        self.counts[bucket_of(ns)] += 1;
        self.total += 1;
        self.max_ns = self.max_ns.max(ns);
        self.min_ns = self.min_ns.min(ns);
    }

    /// Adds every count of `other` (merging per-client histograms).
    pub fn merge(&mut self, other: &Self) {
        for (a, b) in self.counts.iter_mut().zip(other.counts.iter()) {
            *a += b;
        }
        self.total += other.total;
        self.max_ns = self.max_ns.max(other.max_ns);
        self.min_ns = self.min_ns.min(other.min_ns);
    }

    /// How many durations were counted.
    #[must_use]
    pub fn count(&self) -> u64 {
        self.total
    }

    /// The largest duration counted (0 if none).
    #[must_use]
    pub fn max_ns(&self) -> u64 {
        self.max_ns
    }

    /// The smallest duration counted (0 if none).
    #[must_use]
    pub fn min_ns(&self) -> u64 {
        if self.total == 0 { 0 } else { self.min_ns }
    }

    /// The q-quantile (0 ≤ q ≤ 1), as the upper edge of its bucket capped
    /// at the maximum: never below the true value by more than the bucket
    /// width, never above the maximum. 0 if empty.
    #[must_use]
    pub fn quantile_ns(&self, q: f64) -> u64 {
        if self.total == 0 {
            return 0;
        }
        let q = if q.is_finite() {
            q.clamp(0.0, 1.0)
        } else {
            1.0
        };
        // Rank of the wanted sample, 1-based: ceil(q·n), at least 1.
        let rank = ((q * self.total as f64).ceil() as u64).clamp(1, self.total);
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return bucket_upper(i).min(self.max_ns);
            }
        }
        self.max_ns
    }

    /// p50, p99, p99.9 and max, in microseconds.
    #[must_use]
    pub fn summary(&self) -> DurationSummary {
        let us = |ns: u64| ns as f64 / 1e3;
        DurationSummary {
            p50_us: us(self.quantile_ns(0.5)),
            p99_us: us(self.quantile_ns(0.99)),
            p999_us: us(self.quantile_ns(0.999)),
            max_us: us(self.max_ns),
        }
    }
}

/// Quantiles of one histogram, in microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct DurationSummary {
    /// Median (µs).
    pub p50_us: f64,
    /// 99th percentile (µs).
    pub p99_us: f64,
    /// 99.9th percentile (µs).
    pub p999_us: f64,
    /// Largest (µs).
    pub max_us: f64,
}

/// Everything the control loop measures about itself.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoopStats {
    /// The nominal period (ns) the jitter is measured against.
    pub nominal_period_ns: u64,
    /// Wake-up time minus the deadline slept for.
    pub lateness: DurationHistogram,
    /// |time between the starts of consecutive ticks − nominal period|.
    pub period_jitter: DurationHistogram,
    /// Shortest time between consecutive tick starts (ns; 0 before two ticks).
    pub period_min_ns: u64,
    /// Longest time between consecutive tick starts (ns).
    pub period_max_ns: u64,
    /// Time from wake-up to the end of the tick's work.
    pub work: DurationHistogram,
    /// Ticks run.
    pub ticks: u64,
    /// Periods skipped because a tick woke a whole period or more late.
    pub overruns: u64,
    /// Ticks that woke a whole period or more late (each skips ≥ 1 period).
    pub overrun_events: u64,
    /// Telemetry records dropped because the ring was full.
    pub telemetry_dropped: u64,
    /// Applied commands (parameter sets, accepted requests, e-stop
    /// presses) the pump could not be told of (full ring); the name is
    /// from when only parameter sets went that way.
    pub applied_params_dropped: u64,
    /// Ticks whose dt was capped at the configured maximum.
    pub dt_capped: u64,
}

impl LoopStats {
    /// Empty statistics for a loop of `nominal_period_ns`.
    #[must_use]
    pub fn new(nominal_period_ns: u64) -> Self {
        Self {
            nominal_period_ns,
            ..Self::default()
        }
    }

    /// Counts one tick: its lateness, the period since the previous tick
    /// (None for the first) and its work time, all in nanoseconds, and the
    /// periods it skipped.
    pub fn record_tick(
        &mut self,
        lateness_ns: u64,
        period_ns: Option<u64>,
        work_ns: u64,
        skipped: u64,
    ) {
        self.ticks += 1;
        self.lateness.record(lateness_ns);
        if let Some(p) = period_ns {
            self.period_jitter
                .record(p.abs_diff(self.nominal_period_ns));
            self.period_min_ns = if self.period_jitter.count() == 1 {
                p
            } else {
                self.period_min_ns.min(p)
            };
            self.period_max_ns = self.period_max_ns.max(p);
        }
        self.work.record(work_ns);
        if skipped > 0 {
            self.overruns += skipped;
            self.overrun_events += 1;
        }
    }

    /// The figures the API and the bench report.
    #[must_use]
    pub fn snapshot(&self) -> LoopStatsSnapshot {
        LoopStatsSnapshot {
            ticks: self.ticks,
            overruns: self.overruns,
            overrun_events: self.overrun_events,
            telemetry_dropped: self.telemetry_dropped,
            applied_params_dropped: self.applied_params_dropped,
            dt_capped: self.dt_capped,
            lateness: self.lateness.summary(),
            period_jitter: self.period_jitter.summary(),
            period_min_us: self.period_min_ns as f64 / 1e3,
            period_max_us: self.period_max_ns as f64 / 1e3,
            work: self.work.summary(),
        }
    }
}

/// A copy of the loop's figures (part of `GET /api/state`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct LoopStatsSnapshot {
    /// Ticks run.
    pub ticks: u64,
    /// Periods skipped (missed deadlines), never made up.
    pub overruns: u64,
    /// Late wake-ups that skipped at least one period.
    pub overrun_events: u64,
    /// Telemetry records dropped on a full ring.
    pub telemetry_dropped: u64,
    /// Applied commands not published (full ring; 0 unless the pump
    /// stalls while commands keep coming). Named when only parameter sets
    /// went that way.
    #[serde(default)]
    pub applied_params_dropped: u64,
    /// Ticks whose integration dt was capped.
    pub dt_capped: u64,
    /// Wake-up lateness against the absolute deadline.
    pub lateness: DurationSummary,
    /// |tick-to-tick period − nominal|.
    pub period_jitter: DurationSummary,
    /// Shortest tick-to-tick period (µs).
    pub period_min_us: f64,
    /// Longest tick-to-tick period (µs).
    pub period_max_us: f64,
    /// Work per tick (read, control, command, telemetry).
    pub work: DurationSummary,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn buckets_cover_u64_and_are_ordered() {
        assert_eq!(bucket_of(0), 0);
        assert_eq!(bucket_of(31), 31);
        assert_eq!(bucket_of(32), 32);
        assert_eq!(bucket_of(u64::MAX), BUCKETS - 1);
        assert_eq!(bucket_upper(BUCKETS - 1), u64::MAX);
        for i in 1..BUCKETS {
            assert!(bucket_upper(i) > bucket_upper(i - 1));
            assert_eq!(bucket_of(bucket_upper(i)), i);
            assert_eq!(bucket_of(bucket_upper(i - 1) + 1), i);
        }
    }

    #[test]
    fn quantiles_of_a_known_set() {
        let mut h = DurationHistogram::default();
        assert_eq!(h.quantile_ns(0.5), 0);
        for ns in 1..=1000 {
            h.record(ns * 1000); // 1 µs … 1 ms
        }
        let close = |got: u64, want: u64| {
            let rel = (got as f64 - want as f64).abs() / want as f64;
            assert!(rel <= 1.0 / 32.0, "got {got}, want {want}");
        };
        close(h.quantile_ns(0.5), 500_000);
        close(h.quantile_ns(0.99), 990_000);
        close(h.quantile_ns(0.999), 999_000);
        assert_eq!(h.quantile_ns(1.0), 1_000_000);
        assert_eq!(h.max_ns(), 1_000_000);
        assert_eq!(h.min_ns(), 1000);
        let s = h.summary();
        assert!((s.max_us - 1000.0).abs() < 1e-9);
        let mut m = DurationHistogram::default();
        m.record(5);
        m.merge(&h);
        assert_eq!((m.count(), m.min_ns(), m.max_ns()), (1001, 5, 1_000_000));
    }

    #[test]
    fn overruns_and_counts() {
        let mut s = LoopStats::new(2_000_000);
        s.record_tick(100, None, 5_000, 0);
        s.record_tick(7_300_000, Some(9_300_000), 5_000, 3);
        s.record_tick(0, Some(1_999_000), 5_000, 0);
        let snap = s.snapshot();
        assert_eq!(snap.ticks, 3);
        assert_eq!(snap.overruns, 3);
        assert_eq!(snap.overrun_events, 1);
        assert!((snap.lateness.max_us - 7300.0).abs() < 1e-9);
        assert!((snap.period_min_us - 1999.0).abs() < 1e-9);
        assert!((snap.period_max_us - 9300.0).abs() < 1e-9);
        assert!((snap.period_jitter.max_us - 7300.0).abs() < 1e-9);
    }

    proptest! {
        #[test]
        fn quantile_is_within_a_bucket_of_the_sorted_value(
            mut xs in proptest::collection::vec(0u64..10_000_000_000, 1..400),
            q in 0.0f64..=1.0,
        ) {
            let mut h = DurationHistogram::default();
            for x in &xs { h.record(*x); }
            xs.sort_unstable();
            let rank = ((q * xs.len() as f64).ceil() as usize).clamp(1, xs.len());
            let want = xs[rank - 1];
            let got = h.quantile_ns(q);
            prop_assert!(got >= want);
            prop_assert!(got - want <= want / 32 + 1, "got {} want {}", got, want);
        }
    }
}
