//! The dashboard's model: everything it knows, kept apart from drawing so
//! it can be tested and benchmarked without a window.

pub mod column_reducer;
pub mod feed;
pub mod history;
pub mod labels_form;
pub mod params_form;
pub mod path;
pub mod plot_prefs;
pub mod review;
pub mod ring;
pub mod server_state;
pub mod telemetry;

pub use column_reducer::{ColumnReducer, View};
pub use history::{History, Signal};
