//! tandem-core: the pure heart of Tandem — the admittance controller with
//! power-based variable damping and the barrier artificial potential of the
//! ICRA 2025 paper, MIGHTY suction-cup estimation and calibration, the log
//! CSV format and offline replay. No I/O, no threads, no clocks: time comes
//! in as a parameter and bytes as slices, so everything here is testable,
//! replayable bit for bit, and builds for wasm32 for the dashboard.
//!
//! ```
//! use tandem_core::admittance::{Controller, ControllerInput};
//! use tandem_core::mighty::WrenchMap;
//! use tandem_core::params::Params;
//!
//! let mut controller = Controller::new(Params::default()).expect("paper defaults are valid");
//! // The person pulls the object away: all four chambers in tension.
//! let f = [-8.0; 4];
//! let u_h = WrenchMap::default().apply(&f);
//! let mut out = controller.step(&ControllerInput { u_h, f, dt_s: 0.002 });
//! for _ in 0..500 {
//!     out = controller.step(&ControllerInput { u_h, f, dt_s: 0.002 });
//! }
//! assert!(out.v[0] > 0.0, "the robot follows the pull");
//! assert!(out.v[0] <= controller.params().v_max_xy);
//! ```

// Tests compare floats exactly on purpose (bit-for-bit replay) and index
// parallel per-axis arrays.
#![cfg_attr(test, allow(clippy::float_cmp, clippy::needless_range_loop))]

pub mod admittance;
pub mod barrier;
pub mod control;
pub mod effort;
pub mod foxglove;
pub mod go1;
pub mod go2;
pub mod logs;
pub mod loop_stats;
pub mod mighty;
pub mod params;
pub mod preflight;
pub mod protocol;
pub mod ros2;
pub mod sim;
pub mod telemetry;
pub mod trial;
