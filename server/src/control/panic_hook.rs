//! The panic hook, a fail-safe: a panic anywhere in the server commands
//! zero velocity before the process dies. (The fault policy, what the loop
//! does about each abnormal condition, is `tandem_core::control::fault`.) The hook raises a flag the control
//! thread reads every tick (it then commands zero), calls every backend's
//! [`EmergencyStop`] directly (in case the control thread is the one that
//! panicked), waits briefly for the loop to confirm its zero ticks, prints
//! the panic and exits with status 101.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Once, RwLock};
use std::time::{Duration, Instant};

use super::SHUTDOWN_ZERO_TICKS;
use crate::backend::EmergencyStop;

/// The control thread's name (the hook must not wait for itself).
pub const CONTROL_THREAD_NAME: &str = "tandem-control";

static PANICKED: AtomicBool = AtomicBool::new(false);
static ZERO_TICKS_SINCE_PANIC: AtomicU64 = AtomicU64::new(0);
static LOOPS_RUNNING: AtomicUsize = AtomicUsize::new(0);
static STOPS: RwLock<Vec<Arc<dyn EmergencyStop>>> = RwLock::new(Vec::new());
static INSTALL: Once = Once::new();

/// Longest the hook waits for the loop's zero ticks.
const HOOK_WAIT: Duration = Duration::from_millis(200);

/// Whether any thread has panicked (read by the control thread each tick;
/// one relaxed atomic load).
#[must_use]
pub fn panicked() -> bool {
    PANICKED.load(Ordering::Relaxed)
}

/// The control thread counts a zero tick sent after a panic.
pub fn count_zero_tick_after_panic() {
    ZERO_TICKS_SINCE_PANIC.fetch_add(1, Ordering::Relaxed);
}

/// Registers a backend's emergency stop with the hook.
pub fn register(stop: Arc<dyn EmergencyStop>) {
    if let Ok(mut stops) = STOPS.write() {
        stops.push(stop);
    }
}

/// Marks a control loop as running (or, with `false`, stopped), so the
/// hook knows whether to wait for one.
pub fn loop_running(running: bool) {
    if running {
        LOOPS_RUNNING.fetch_add(1, Ordering::SeqCst);
    } else {
        LOOPS_RUNNING.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Installs the hook (once per process; later calls do nothing).
pub fn install() {
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICKED.store(true, Ordering::SeqCst);
            if let Ok(stops) = STOPS.try_read() {
                for stop in stops.iter() {
                    stop.command_zero();
                }
            }
            let on_control = std::thread::current().name() == Some(CONTROL_THREAD_NAME);
            if !on_control && LOOPS_RUNNING.load(Ordering::SeqCst) > 0 {
                let start = Instant::now();
                while ZERO_TICKS_SINCE_PANIC.load(Ordering::Relaxed) < SHUTDOWN_ZERO_TICKS
                    && start.elapsed() < HOOK_WAIT
                {
                    std::thread::sleep(Duration::from_millis(1));
                }
                // Let the telemetry pump flush the zero ticks out.
                std::thread::sleep(Duration::from_millis(20));
            }
            previous(info);
            std::process::exit(101);
        }));
    });
}
