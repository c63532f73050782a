//! The hardware links (DESIGN §4, §5). Their local stand-ins (a fake Go1
//! and a fake MIGHTY cup) are the tandem-standins crate, which the link
//! tests below run against; `tandem bench udp` is in the binary.
//!
//! - [`go1_udp`]: the Unitree Go1 high-level UDP link, driven from the
//!   control thread: one non-blocking socket, fixed buffers, health counters.
//! - [`mighty_serial`]: the MIGHTY cup's serial link: a named reader thread
//!   that frames and parses `p3,p4,p5,p1,p2` lines, converts them through the
//!   calibration and publishes the latest sample lock-free
//!   ([`latest_sample`]).
//!
//! ```no_run
//! use tandem_server::links::go1_udp::{Go1Link, Go1LinkConfig};
//! use tandem_core::go1::{HighCmd, HIGH_LEVEL_FLAG};
//!
//! let config = Go1LinkConfig {
//!     robot_addr: "127.0.0.1:8082".parse().expect("address"),
//!     local_port: 0,
//!     ..Go1LinkConfig::default()
//! };
//! let mut link = Go1Link::bind(&config).expect("bind");
//! link.send(&HighCmd::stand(HIGH_LEVEL_FLAG));
//! let now = std::time::Instant::now();
//! let report = link.drain(now);
//! println!("{} states, health {:?}", report.good, link.health(now));
//! ```

// Tests compare bit-exact round trips of floats on purpose.
#![cfg_attr(test, allow(clippy::float_cmp))]

pub mod calibration_file;
pub mod foreign_watch;
pub mod go1_udp;
pub mod go2;
pub mod latest_sample;
pub mod line_framer;
pub mod mighty_serial;
pub mod pressure_recorder;
pub mod ros2_base;
pub mod sensor_gate;
pub mod serial_health;
pub mod stop_duty;

#[cfg(test)]
mod tests;
