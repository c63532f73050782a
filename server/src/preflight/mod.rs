//! The pre-flight's measuring (`tandem doctor`, `GET /api/preflight`):
//! the links' own code opened for a few seconds, their counters turned
//! into the figures `tandem_core::preflight` judges. Measuring never
//! commands motion: the only command sent is the configured stand command
//! (zero velocity), every 2 ms, like the loop sends while idle.
//!
//! - [`robot`]: binds the Go1 link ([`crate::links::go1_udp`]) and listens
//!   for two seconds while sending the stand command;
//! - [`go2_robot`]: opens the Go2 link ([`crate::links::go2`]) and listens
//!   for two seconds after discovery while sending only stops;
//! - [`sensor`]: opens the MIGHTY link ([`crate::links::mighty_serial`],
//!   its framer, parser and plausibility gate) and reads three seconds;
//! - [`calibration`]: loads the file `serve` would use
//!   ([`crate::links::calibration_file`]);
//! - [`live`]: the same figures from a running robot server's live links
//!   (their counters over a window), for `GET /api/preflight`.
//!
//! The server's verdict and the operator's overrides are
//! [`crate::preflight_board`], a leaf the operator layer's Start gate and
//! the recorder read without importing the links.
//!
//! The host's loop is measured by running the real server's control loop
//! (the binary's `bench loop` code); its figures come in as
//! [`tandem_core::preflight::HostMeasurement`].

pub mod calibration;
pub mod go2_robot;
pub mod live;
pub mod robot;
pub mod sensor;
