//! The benches of `tandem bench …`, beside the commands that run them
//! (`cmd/bench*.rs`). They measure the server and its Go1 link from the
//! outside, through tandem-server's public API, so the server library
//! carries none of them:
//!
//! - [`control_loop`]: `tandem bench loop`, the control loop's lateness and
//!   overruns and the tick-to-client latency with N WebSocket clients and
//!   M Foxglove clients ([`foxglove_clients`]).
//! - [`flood`] (with its clients): `tandem bench flood`, the REST e-stop's
//!   answer time under a flood of connections.
//! - [`udp`]: `tandem bench udp`, UDP round trip and HighCmd send-time
//!   jitter of the server's Go1 link against a robot or the stand-in
//!   (tandem-standins). It needs both crates, and only this binary depends
//!   on both (the stand-ins must not depend on the server whose link
//!   tests use them).
//! - [`ui`] (with its server, report, profile summaries and the DevTools
//!   client [`cdp`]):
//!   `tandem bench ui`, the dashboard's frame rate and staleness in
//!   headless Chromium, or with `--native` ([`ui_native`]) the native
//!   console's under Xvfb.
//! - [`drive_latency`]: `tandem bench drive`, manual drive's key press →
//!   HighCmd latency from the page or the native console, against the
//!   stand-ins.
//! - [`estop_load`]: `tandem bench estop`, the e-stop's round trip through
//!   REST and Foxglove, idle and under streaming load.

pub mod cdp;
pub mod control_loop;
pub mod drive_latency;
pub mod estop_load;
pub mod flood;
mod flood_clients;
mod foxglove_clients;
pub mod udp;
pub mod ui;
pub mod ui_native;
pub mod ui_profile;
pub mod ui_report;
pub mod ui_server;
