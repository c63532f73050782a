//! The dashboard's model: everything it knows, kept apart from drawing so
//! it can be tested and benchmarked without a window.

pub mod decimate;
pub mod history;
pub mod link;
pub mod params_form;
pub mod path;
pub mod ring;
pub mod server_state;
pub mod telemetry;

pub use decimate::{Decimator, View};
pub use history::{History, Signal};
