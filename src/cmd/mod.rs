//! One module per subcommand, plus the flags they share.

pub mod bench;
pub mod bench_dds;
pub mod bench_estop;
pub mod bench_flood;
pub mod bench_udp;
pub mod calibrate;
pub mod calibrate_bap;
pub mod calibrate_lag;
pub mod controller_args;
pub mod doctor;
pub mod export;
pub mod fake_go1;
pub mod fake_go2;
pub mod fake_mighty;
pub mod population;
pub mod replay;
pub mod replay_trial;
pub mod serve;
pub mod sign_check;
pub mod sim;
pub mod trials;
#[cfg(feature = "ui")]
pub mod ui;
