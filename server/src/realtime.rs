//! Real-time set-up of the control thread: SCHED_FIFO and memory locking
//! where the OS allows them, with one warning where it does not.
//!
//! Memory: `mlockall(MCL_CURRENT)` only, called on the control thread once
//! everything it touches exists — the backend, supervisor, statistics and
//! rings are built before the thread starts and moved into it, and its
//! stack is pre-faulted here first — so every page the loop needs is
//! resident and stays so. No `MCL_FUTURE`: that would lock every
//! later allocation of the whole process, so a request handler's heap
//! growth (a large download, a burst of WebSocket clients) would be pinned
//! in RAM for good, and an allocation beyond `RLIMIT_MEMLOCK` would fail
//! outright. The loop itself allocates nothing in steady state (DESIGN §4,
//! `core/tests/no_alloc`), so it has no later pages to lose; what request
//! handlers allocate afterwards may be paged like any process memory. One
//! bound remains, not a leak: address space malloc had already reserved
//! for a thread arena when the lock was taken (≤ 64 MiB per arena) stays
//! locked, so heap growth into it is locked too; `locked_kib` (`VmLck`)
//! counts those reservations, which is why it exceeds the resident size.

use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
    set_thread_priority_and_policy, thread_native_id,
};

/// What the control thread got: a wire type (`GET /api/state`'s
/// `loop.realtime`), so it lives in the one contract.
pub use tandem_core::protocol::state::RealtimeReport;

/// Bytes of stack the thread touches up front so its first ticks take no
/// page faults (with the memory locked they stay resident).
const STACK_PREFAULT_BYTES: usize = 256 * 1024;

/// Makes the calling thread real-time: SCHED_FIFO at `priority` (1–99; 0
/// skips it) and, if `lock_memory`, locks the pages mapped now (see the
/// module doc). Call it on the control thread before its first tick, after
/// everything the loop touches has been built.
pub fn make_current_thread_realtime(priority: u8, lock_memory: bool) -> RealtimeReport {
    let mut report = RealtimeReport::default();
    let mut problems = Vec::new();
    if priority > 0 {
        match set_current_thread_fifo(priority) {
            Ok(()) => report.fifo_priority = Some(priority),
            Err(e) => problems.push(e),
        }
    }
    // Touched first, so the lock below covers it.
    prefault_stack();
    if lock_memory {
        use nix::sys::mman::{MlockAllFlags, mlockall};
        match mlockall(MlockAllFlags::MCL_CURRENT) {
            Ok(()) => {
                report.memory_locked = true;
                report.locked_kib = locked_kib();
            }
            Err(e) => problems.push(format!("mlockall refused: {e}")),
        }
    }
    if !problems.is_empty() {
        report.warning = Some(format!(
            "control thread runs without full real-time support ({}); expect more lateness",
            problems.join("; ")
        ));
    }
    report
}

/// Puts the calling thread under SCHED_FIFO at `priority` (1–99).
///
/// # Errors
/// Why the OS refused.
pub fn set_current_thread_fifo(priority: u8) -> Result<(), String> {
    let value =
        ThreadPriorityValue::try_from(priority).map_err(|e| format!("priority {priority}: {e}"))?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| format!("SCHED_FIFO {priority} refused: {e:?}"))
}

fn prefault_stack() {
    let buf = [0u8; STACK_PREFAULT_BYTES];
    std::hint::black_box(&buf);
}

/// `VmLck` of this process (KiB), from /proc/self/status.
fn locked_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    parse_vm_lck(&status)
}

/// The `VmLck:` line of a /proc status text, in KiB.
fn parse_vm_lck(status: &str) -> Option<u64> {
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmLck:"))
        .and_then(|v| v.trim().strip_suffix("kB"))
        .and_then(|v| v.trim().parse().ok())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vm_lck_is_read_from_proc_status_text() {
        let text = "Name:\ttandem\nVmPeak:\t  123 kB\nVmLck:\t   40960 kB\nVmRSS:\t 1 kB\n";
        assert_eq!(parse_vm_lck(text), Some(40_960));
        assert_eq!(parse_vm_lck("VmRSS:\t1 kB\n"), None);
    }

    #[test]
    fn without_locking_nothing_is_claimed_locked() {
        let r = make_current_thread_realtime(0, false);
        assert!(!r.memory_locked);
        assert_eq!(r.locked_kib, None);
        assert_eq!(r.warning, None);
    }
}
