//! The dashboard's benches, beside the commands that run them (`cmd/`).
//! They measure the dashboard from outside, as its user sees it, against
//! `tandem serve` child processes ([`server`]):
//!
//! - [`ui`] (with its report [`ui_report`] and profile summaries
//!   [`ui_profile`]): `tandem-dev bench ui`, the dashboard's frame rate and
//!   staleness in headless Chromium, or with `--native` ([`ui_native`]) the
//!   native console's under Xvfb.
//! - [`drive_latency`]: `tandem-dev bench drive`, manual drive's key press
//!   → HighCmd latency from the page or the native console, against the
//!   stand-ins.

pub mod drive_latency;
pub mod server;
pub mod ui;
pub mod ui_native;
pub mod ui_profile;
pub mod ui_report;
