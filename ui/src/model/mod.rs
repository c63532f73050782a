//! The dashboard's model: everything it knows, kept apart from drawing so
//! it can be tested and benchmarked without a window.

pub mod banner;
pub mod calibration;
pub mod column_reducer;
pub mod control;
pub mod drive;
pub mod feed;
pub mod history;
pub mod hold;
pub mod labels_form;
pub mod last_error;
pub mod live;
pub mod params_form;
pub mod path;
pub mod pending;
pub mod plot_prefs;
pub mod preflight;
pub mod recordings;
pub mod review;
pub mod review_play;
pub mod ring;
pub mod server_state;
pub mod shadow;
pub mod sign_check;
pub mod telemetry;
#[cfg(not(target_arch = "wasm32"))]
pub mod trial_file;
pub mod trial_load;

pub use column_reducer::{ColumnReducer, View};
pub use history::{History, Signal};
