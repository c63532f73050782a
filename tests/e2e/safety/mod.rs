//! Issue 11's regression tests: one per defect the hostile test of
//! `tandem serve` found, each against the real binary. Every test here
//! failed on main before the fix (the closing note names the commit).

mod estop;
mod http_surface;
mod params;
mod recordings;
mod resources;
mod robot_link;
mod sensor;
mod telemetry_memory;
