//! The hardware path end to end: the real `tandem serve --backend
//! go1` against a stand-in Go1 over loopback UDP and a stand-in MIGHTY cup
//! on a real pseudo-terminal. `rig` holds the harness; `control_path`
//! checks what reaches the robot, `safety` the stop rules, `shadow` shadow
//! mode (only stand reaches the robot), `timing` the measured ages and
//! lag, `cli` the three binaries together.

// Commands are compared bit for bit with the controller's output on purpose.
#![allow(clippy::float_cmp)]

mod calibration_lag;
mod cli;
mod control_path;
mod drive;
pub(crate) mod rig;
mod safety;
mod shadow;
mod timing;
mod trial_replay;
