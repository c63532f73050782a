//! The control thread's clock: CLOCK_MONOTONIC in nanoseconds, and the
//! absolute-deadline wait (sleep with `clock_nanosleep(TIMER_ABSTIME)` to
//! just before the deadline, then spin on the clock). Reading the clock is
//! a vDSO call, not a syscall; the sleep is the loop's one syscall besides
//! link I/O.

use nix::errno::Errno;
use nix::sys::time::TimeSpec;
use nix::time::{ClockId, ClockNanosleepFlags, clock_gettime, clock_nanosleep};

const NANOS_PER_SEC: u64 = 1_000_000_000;

/// Nanoseconds on CLOCK_MONOTONIC (the clock of every deadline, of the
/// telemetry epoch and of the bench's latency figures).
#[must_use]
pub fn now_ns() -> u64 {
    let ts = clock_gettime(ClockId::CLOCK_MONOTONIC)
        .expect("CLOCK_MONOTONIC is always available on Linux");
    let secs = u64::try_from(ts.tv_sec()).unwrap_or(0);
    let nanos = u64::try_from(ts.tv_nsec()).unwrap_or(0);
    secs * NANOS_PER_SEC + nanos
}

fn timespec(ns: u64) -> TimeSpec {
    let secs = i64::try_from(ns / NANOS_PER_SEC).unwrap_or(i64::MAX);
    let nanos = i64::try_from(ns % NANOS_PER_SEC).unwrap_or(0);
    TimeSpec::new(secs, nanos)
}

/// Waits until CLOCK_MONOTONIC reads at least `deadline_ns`: sleeps to
/// `spin_ns` before it (absolute, so no drift and no early wake from a
/// relative sleep computed too soon), then spins. Returns at once if the
/// deadline has passed.
pub fn wait_until(deadline_ns: u64, spin_ns: u64) {
    let sleep_to = deadline_ns.saturating_sub(spin_ns);
    if now_ns() < sleep_to {
        let ts = timespec(sleep_to);
        // An interrupted sleep simply sleeps again to the same instant.
        while clock_nanosleep(
            ClockId::CLOCK_MONOTONIC,
            ClockNanosleepFlags::TIMER_ABSTIME,
            &ts,
        ) == Err(Errno::EINTR)
        {}
    }
    while now_ns() < deadline_ns {
        std::hint::spin_loop();
    }
}

/// A plain absolute sleep without the spin, for helper threads that need
/// steady wake-ups but not microseconds.
pub fn sleep_until(deadline_ns: u64) {
    wait_until(deadline_ns, 0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waits_at_least_to_the_deadline() {
        let start = now_ns();
        let deadline = start + 3_000_000;
        wait_until(deadline, 200_000);
        let woke = now_ns();
        assert!(woke >= deadline);
        assert!(woke - deadline < 50_000_000, "not absurdly late");
        // A past deadline returns at once.
        let t = now_ns();
        wait_until(t - 1, 200_000);
        assert!(now_ns() - t < 10_000_000);
    }

    #[test]
    fn monotonic() {
        let a = now_ns();
        let b = now_ns();
        assert!(b >= a);
        assert_eq!(timespec(1_500_000_000), TimeSpec::new(1, 500_000_000));
    }
}
