//! The 2 ms control thread and its inbox.

mod inbox;
mod thread;

pub use inbox::{ControlCommand, ControlInbox, InboxError};
pub use thread::{
    ControlLinks, ControlThread, ControlThreadConfig, LoopReport, SHUTDOWN_ZERO_TICKS, spawn,
};
