//! The dashboard end to end through external tools: headless Chromium on
//! the served page, the native console under Xvfb. A test binary of its own
//! so that cargo runs it after `e2e`, never beside it: SwiftShader and
//! lavapipe take both cores of a 2-core CI machine, and beside them the
//! hardware tests' UDP peers were starved into losing packets. Within it
//! the consoles take turns ([`one_at_a_time`]) for the same reason.

mod browser;
mod browser_drive;
mod browser_study;
mod cdp;
mod external;
mod native_ui;
// Shared with `e2e`; this binary uses the served harness and HTTP, not the
// WebSocket or CSV helpers.
#[allow(dead_code)]
#[path = "../e2e/support/mod.rs"]
mod support;

/// Held by each test that starts a console (Chromium or the native window)
/// for its whole run: two SwiftShader pages on a 2-core machine starve
/// each other's frames, and a page whose state falls stale lets go of its
/// drive, as it should.
pub fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static CONSOLE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    // A test that failed holding it leaves nothing to protect.
    CONSOLE
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}
