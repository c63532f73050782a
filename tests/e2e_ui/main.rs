//! The dashboard end to end through external tools: headless Chromium on
//! the served page, the native console under Xvfb. A test binary of its own
//! so that cargo runs it after `e2e`, never beside it: SwiftShader and
//! lavapipe take both cores of a 2-core CI machine, and beside them the
//! hardware tests' UDP peers were starved into losing packets.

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
