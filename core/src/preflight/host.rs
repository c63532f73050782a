//! The host's check: the real control loop run for a while at its 2 ms
//! period (what `tandem bench loop` measures), its lateness against the
//! absolute deadlines, and whether real-time scheduling and memory
//! locking were granted.

use super::verdict;
use crate::protocol::preflight::PreflightCheck;

/// Largest p99 of the wake-up lateness, µs: one 2 ms tick, so 99 of
/// 100 commands leave before the next is due (a busy 2-core machine with
/// SCHED_FIFO measured 1.1 to 2.3 ms while others compiled; an idle one
/// tens of µs).
pub const LOOP_P99_LIMIT_US: f64 = 2000.0;
/// Largest single stall, µs (worst lateness or longest period beyond the
/// nominal one): half the robot link's 100 ms timeout, so one stall cannot
/// by itself take the loop near a link fault.
pub const LOOP_MAX_LIMIT_US: f64 = 50_000.0;

/// What the loop measured about itself.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HostMeasurement {
    /// Seconds run.
    pub seconds: f64,
    /// Ticks run.
    pub ticks: u64,
    /// Nominal period, µs.
    pub period_us: f64,
    /// Lateness p99, µs.
    pub lateness_p99_us: f64,
    /// Lateness max, µs.
    pub lateness_max_us: f64,
    /// Longest tick-to-tick period, µs.
    pub period_max_us: f64,
    /// Periods skipped.
    pub overruns: u64,
    /// SCHED_FIFO priority granted, if any.
    pub fifo_priority: Option<u8>,
    /// Memory locked.
    pub memory_locked: bool,
    /// The clock the loop sleeps on, and its resolution (text).
    pub clock: String,
}

/// The loop's check.
pub(super) fn check(m: &HostMeasurement) -> PreflightCheck {
    let stall_us = m
        .lateness_max_us
        .max(m.period_max_us - m.period_us)
        .max(0.0);
    let fifo = m.fifo_priority.map_or_else(
        || "SCHED_FIFO not granted".to_owned(),
        |p| format!("SCHED_FIFO {p}"),
    );
    let memory = if m.memory_locked {
        "memory locked"
    } else {
        "memory not locked"
    };
    let ok = m.ticks > 0 && m.lateness_p99_us <= LOOP_P99_LIMIT_US && stall_us <= LOOP_MAX_LIMIT_US;
    let hint = if m.fifo_priority.is_none() || !m.memory_locked {
        "the loop is late without real-time scheduling: run as root or grant rtprio and memlock (limits.conf, CAP_SYS_NICE, CAP_IPC_LOCK), close other programs, plug the laptop in".to_owned()
    } else {
        "the loop is late even with real-time scheduling: close other programs, plug the laptop in, switch off power saving, or use another machine".to_owned()
    };
    verdict(
        "loop",
        ok,
        format!(
            "{} ticks in {:.1} s: lateness p99 {:.0} µs, worst stall {:.0} µs, {} overruns; {fifo}, {memory}; {}",
            m.ticks, m.seconds, m.lateness_p99_us, stall_us, m.overruns, m.clock
        ),
        format!(
            "p99 ≤ {LOOP_P99_LIMIT_US:.0} µs, stall ≤ {:.0} ms at {:.0} ms",
            LOOP_MAX_LIMIT_US / 1e3,
            m.period_us / 1e3
        ),
        hint,
    )
}
