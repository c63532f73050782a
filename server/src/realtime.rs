//! Real-time set-up of the control thread: SCHED_FIFO and memory locking
//! where the OS allows them, with one warning where it does not.

use serde::Serialize;
use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
    set_thread_priority_and_policy, thread_native_id,
};

/// What the control thread got.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct RealtimeReport {
    /// SCHED_FIFO priority granted (None: normal scheduling).
    pub fifo_priority: Option<u8>,
    /// mlockall(MCL_CURRENT | MCL_FUTURE) succeeded.
    pub memory_locked: bool,
    /// Why something was not granted (logged once as a warning).
    pub warning: Option<String>,
}

/// Bytes of stack the thread touches up front so its first ticks take no
/// page faults (with the memory locked they stay resident).
const STACK_PREFAULT_BYTES: usize = 256 * 1024;

/// Makes the calling thread real-time: SCHED_FIFO at `priority` (1–99; 0
/// skips it) and, if `lock_memory`, locks the process's memory. Call it on
/// the control thread before its first tick.
pub fn make_current_thread_realtime(priority: u8, lock_memory: bool) -> RealtimeReport {
    let mut report = RealtimeReport::default();
    let mut problems = Vec::new();
    if priority > 0 {
        match set_current_thread_fifo(priority) {
            Ok(()) => report.fifo_priority = Some(priority),
            Err(e) => problems.push(e),
        }
    }
    if lock_memory {
        use nix::sys::mman::{MlockAllFlags, mlockall};
        match mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE) {
            Ok(()) => report.memory_locked = true,
            Err(e) => problems.push(format!("mlockall refused: {e}")),
        }
    }
    prefault_stack();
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
