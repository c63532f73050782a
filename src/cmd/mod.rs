//! One module per subcommand, plus the flags they share.

pub mod bench;
pub mod controller_args;
pub mod replay;
pub mod serve;
pub mod sim;
#[cfg(feature = "ui")]
pub mod ui;
