//! One module per command: its flags, their checks and its output.

pub mod bench_drive;
pub mod bench_ui;
