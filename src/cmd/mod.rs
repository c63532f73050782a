//! One module per subcommand, plus the flags they share.

pub mod controller_args;
pub mod replay;
pub mod sim;
