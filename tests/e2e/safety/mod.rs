//! Regression tests of the attacks hostile tests of `tandem serve` tried,
//! one per hole they found, each against the real binary: every test here
//! failed before its fix.

mod estop;
mod estop_load;
mod fit_pool;
mod foxglove_deaf;
mod full_disk;
mod http_surface;
mod killed_trial;
mod origins;
mod params;
mod recording_files;
mod recordings;
mod resources;
mod robot_link;
mod roles;
mod sensor;
mod start_preload;
mod telemetry_memory;
mod trial_file;
