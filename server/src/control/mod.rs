//! The 2 ms control thread, its inbox, the outcome of each command, the
//! e-stop signal and manual drive's ring.

mod applied;
pub mod automation;
pub mod drive;
pub mod estop_signal;
mod inbox;
pub mod outcome;
pub mod panic_hook;
mod thread;

pub use applied::{APPLIED_RING, AppliedParams};
pub use inbox::{ControlCommand, ControlInbox, InboxError, InboxReceiver, QueuedCommand};
pub use outcome::Outcome;
pub use thread::{
    ControlLinks, ControlThread, ControlThreadConfig, LoopReport, SHUTDOWN_ZERO_TICKS, spawn,
};
