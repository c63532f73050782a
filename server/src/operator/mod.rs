//! The operator layer: the one way every door (REST, the Foxglove port,
//! the dashboard through REST, and any door to come) writes into the
//! control loop. It owns the loop's inbox, the e-stop word, the parameter
//! patch and its lock, shadow mode's requests, the trial labels, automation's arming, the drive
//! lease and the simulated person; a door reads its transport's bytes
//! into the typed requests here ([`body`]), calls one method, and maps
//! the [`OperatorError`] to its own form. So a request takes one path
//! whichever door it came in by: the same validation, the same
//! acknowledgement by a telemetry record, the same trial event (DESIGN §8:
//! one owner per state, one way in), and no door imports another.
//!
//! Every method that changes the loop answers once a record shows the
//! loop applied it, or refuses with the rule, or withdraws the request
//! unapplied; none leaves a request queued that nobody waits for.

pub mod body;
mod control;
pub mod drive;
mod error;
mod estop;
mod labels;
mod params;
mod preflight;
mod shadow;
mod sign_check;
mod sim;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;
use std::time::Duration;

pub use drive::{DriveHolder, DriveRefusal};
pub use error::OperatorError;
pub use estop::source_of as estop_source;
pub use sim::{HAND_FORCE_MAX_N, HAND_TORQUE_MAX_NM};

use crate::backend::BackendKind;
use crate::backend::sim::SimHandle;
use crate::control::ControlInbox;
use crate::control::automation::AutomationBoard;
use crate::control::drive::DriveHandle;
use crate::preflight_board::PreflightBoard;
use crate::recorder::RecorderHandle;
use crate::sign_check::SignCheckRun;
use crate::telemetry::StatusBoard;
use crate::trial_labels::LabelStore;

/// How long a request waits for the loop to show it applied.
pub const ACK_TIMEOUT: Duration = Duration::from_millis(500);

/// What the layer is built from (the server's start hands it over).
#[derive(Debug)]
pub struct OperatorParts {
    /// Which backend runs (a start on the robot needs a person's token or
    /// armed automation).
    pub backend: BackendKind,
    /// The control loop's inbox.
    pub inbox: ControlInbox,
    /// The e-stop word the loop reads every tick.
    pub estop: Arc<AtomicU64>,
    /// Latest record and applied parameters: every acknowledgement.
    pub board: Arc<StatusBoard>,
    /// The labels of the next trials (the recorder reads them too).
    pub labels: Arc<LabelStore>,
    /// The recorder (absent when recording is off): a start is admitted
    /// only if it can record the trial.
    pub recorder: Option<RecorderHandle>,
    /// Where recordings are written (absent when recording is off).
    pub recordings_dir: Option<PathBuf>,
    /// A start needs free space for this much trial (min).
    pub min_free_minutes: f64,
    /// The sim's inbox (sim backend only).
    pub sim: Option<SimHandle>,
    /// `[sim.world]` keys, laid under scenarios started live.
    pub sim_world: tandem_core::sim::ScenarioPatch,
    /// Manual drive's ring and counters.
    pub drive: Arc<DriveHandle>,
    /// Manual drive's limits (`[drive]`).
    pub drive_limits: tandem_core::control::DriveLimits,
    /// The pre-flight's verdict and overrides: a live Start on the robot
    /// waits for them ([`preflight`]).
    pub preflight: Arc<PreflightBoard>,
}

/// The operator layer: cheap to share as `Arc<Operator>`.
#[derive(Debug)]
pub struct Operator {
    parts: OperatorParts,
    /// Automation's arming (`POST /api/automation/arm`), as the e-stop
    /// press it was armed after.
    automation: AutomationBoard,
    /// Held by a patch from reading the applied set until the loop's
    /// verdict: patches apply one after another, each on top of the last,
    /// and reach the recorder in the order the loop applied them.
    patch_lock: tokio::sync::Mutex<()>,
    /// Held by a shadow change and by a start from their check to the
    /// loop's verdict: a start knows whether it starts in shadow.
    shadow_lock: tokio::sync::Mutex<()>,
    /// The sign check's progress and its task's generation.
    sign_check: Arc<SignCheckRun>,
}

impl Operator {
    /// The layer over `parts`, automation disarmed.
    #[must_use]
    pub fn new(parts: OperatorParts) -> Self {
        Self {
            parts,
            automation: AutomationBoard::default(),
            patch_lock: tokio::sync::Mutex::new(()),
            shadow_lock: tokio::sync::Mutex::new(()),
            sign_check: Arc::default(),
        }
    }

    /// Which backend runs.
    #[must_use]
    pub fn backend(&self) -> BackendKind {
        self.parts.backend
    }

    fn board(&self) -> &StatusBoard {
        &self.parts.board
    }

    fn estop_word(&self) -> u64 {
        self.parts.estop.load(std::sync::atomic::Ordering::SeqCst)
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod shadow_tests;
