//! tandem-standins: the hardware's local stand-ins, so that the whole
//! hardware path (the go1 backend, its links and the binary) runs on one
//! machine with nothing attached. Used by the binary's `tandem fake-go1` and
//! `tandem fake-mighty`, by `tandem bench udp`, by tandem-dev's `bench
//! drive`, and by the tests of tandem-server's links and the end-to-end
//! tests. Nothing here is part of the server: it depends on tandem-core
//! only (its packet codec, the cup's calibration and the simulator's cup
//! model).
//!
//! - [`fake_go1`]: a stand-in Unitree Go1 on a UDP port (DESIGN §5).
//! - [`fake_mighty`]: a stand-in MIGHTY cup on a pseudo-terminal ([`pty`])
//!   that prints `p3,p4,p5,p1,p2` lines (DESIGN §4) from a
//!   [`simulated_cup::SimulatedCup`] — the simulator's cup model
//!   (`tandem_core::sim::cup`) read through the inverse calibration.
//! - [`cup_commands`] and [`keyboard`]: what the person does to the cup,
//!   typed, keyed or scripted.
//!
//! ```
//! use tandem_core::mighty::{Calibration, format_line, parse_line};
//! use tandem_standins::simulated_cup::{CupInput, SimulatedCup};
//!
//! // The line the fake cup prints for a 20 N pull, read back as the server
//! // reads it: every chamber in tension by 5 N.
//! let cal = Calibration::default();
//! let mut cup = SimulatedCup::new(cal, 0.0, 1);
//! let line = format_line(&cup.pressures(&CupInput { pull_n: 20.0, ..CupInput::default() }));
//! let forces = cal.chamber_forces(&parse_line(&line).expect("a MIGHTY line"));
//! // (within the line's two decimals)
//! assert!(forces.iter().all(|f| (f + 5.0).abs() < 0.01), "{forces:?}");
//! ```

// Tests compare bit-exact round trips of floats on purpose.
#![cfg_attr(test, allow(clippy::float_cmp))]

pub mod cup_commands;
pub mod fake_go1;
pub mod fake_go2;
pub mod fake_mighty;
pub mod keyboard;
pub mod pty;
pub mod simulated_cup;
