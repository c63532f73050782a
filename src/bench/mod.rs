//! The benches of `tandem bench …`, beside the commands that run them
//! (`cmd/bench*.rs`): what a lab runs to check its own machine and robot
//! link. They measure the server and its Go1 link from the outside,
//! through tandem-server's public API, so the server library carries none
//! of them. The dashboard's benches (a browser, Xvfb, xdotool) are
//! developer tools in the tandem-dev crate (`dev/`), not part of this
//! binary.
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
//! - [`estop_load`] (with its server, [`serve_child`]): `tandem bench
//!   estop`, the e-stop's round trip through REST and Foxglove, idle and
//!   under streaming load.

pub mod control_loop;
pub mod dds;
pub mod estop_load;
pub mod flood;
mod flood_clients;
mod foxglove_clients;
mod serve_child;
pub mod udp;
