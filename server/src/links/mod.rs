//! The hardware links (DESIGN §4, §5) and their local stand-ins.
//!
//! - [`go1_udp`]: the Unitree Go1 high-level UDP link, driven from the
//!   control thread: one non-blocking socket, fixed buffers, health counters.
//! - [`mighty_serial`]: the MIGHTY cup's serial link: a named reader thread
//!   that frames and parses `p3,p4,p5,p1,p2` lines, converts them through the
//!   calibration and publishes the latest sample lock-free
//!   ([`latest_sample`]).
//! - [`fake_go1`] and [`fake_mighty`]: a stand-in robot over loopback UDP and
//!   a stand-in cup on a pseudo-terminal, so the whole hardware path runs on
//!   one machine.
//! - [`udp_bench`]: round-trip time and send-time jitter of the Go1 link.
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
pub mod cup_commands;
pub mod fake_go1;
pub mod fake_mighty;
pub mod go1_udp;
pub mod keyboard;
pub mod latest_sample;
pub mod line_framer;
pub mod mighty_serial;
pub mod pressure_recorder;
pub mod pty;
pub mod sensor_gate;
pub mod serial_health;
pub mod simulated_cup;
pub mod udp_bench;

#[cfg(test)]
mod tests;
