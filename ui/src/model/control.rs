//! The operator's control actions: the top bar's buttons, the E-STOP key
//! and the manual drive's entry. The model decides which of them the state
//! allows ([`availability`](crate::model::banner::availability)) and which
//! one a press of the deadman needs ([`DriveState::frame`]); the api maps
//! each onto its route, `POST /api/control/{action}`.
//!
//! [`DriveState::frame`]: crate::model::drive::DriveState::frame

/// One control action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlAction {
    /// Start the controller.
    Start,
    /// Stop: zero velocity, then idle.
    Stop,
    /// Emergency stop: latches until a reset that names it.
    Estop,
    /// Clear a stop, a detachment or an e-stop, and the run's state. An
    /// e-stop is cleared only by naming its number (DESIGN §8); the
    /// dashboard names it after the operator confirmed.
    Reset {
        /// The e-stop press being cleared.
        estop: Option<u64>,
    },
    /// Enter manual drive, from idle only: the robot then moves
    /// only while the deadman's lease on `/ws/drive` holds.
    Manual,
}
