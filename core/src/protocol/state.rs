//! `GET /api/state` (and `GET /api/health`): backend, control state, BAP
//! and damping mode, the parameters, link health, the loop's statistics
//! and the connection and telemetry fan-out counters.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use crate::control::lag_watch::{LagAxis, LagStatus};
pub use crate::control::{ControlMode, EstopSource, LagReport, LagWarning, LinkStatus};
pub use crate::loop_stats::{DurationSummary, LoopStatsSnapshot};
pub use crate::params::{DampingMode, Params};

/// Which backend the server runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The embedded simulator (DESIGN §7).
    #[default]
    Sim,
    /// The Unitree Go1 over UDP and the MIGHTY cup over serial (DESIGN §4–5).
    Go1,
    /// The Unitree Go2 over DDS and the MIGHTY cup over serial.
    Go2,
    /// A ROS 2 mobile base and the MIGHTY cup over serial.
    Ros2,
}

impl Backend {
    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Sim => "sim",
            Self::Go1 => "go1",
            Self::Go2 => "go2",
            Self::Ros2 => "ros2",
        }
    }
}

/// The `hardware` part as a reader that does not use it holds it: any
/// object (the dashboard ignores it).
pub type HardwareObject = serde_json::Map<String, serde_json::Value>;

/// The body of `GET /api/state`. `H` is the go1 backend's `hardware`
/// report: the server writes (and documents) its own typed report, the
/// links' counters (`tandem_server::backend::go1_status::HardwareReport`,
/// docs/hardware.md), which live with the links; a reader that does not
/// show them reads [`HardwareObject`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(rename = "StateReply")]
pub struct StateReply<H = HardwareObject> {
    /// `sim` | `go1`.
    pub backend: Backend,
    /// idle | running | estopped | detached.
    pub control: ControlMode,
    /// BAP on (as the loop's latest tick has it).
    pub bap: bool,
    /// variable | low | high (as the loop's latest tick has it).
    pub damping_mode: DampingMode,
    /// All parameters.
    pub params: Params,
    /// The object is off.
    pub detached: bool,
    /// Shadow mode (as the loop's latest tick has it): the controller
    /// runs and its commands are recorded and shown, but the robot is sent
    /// only the stand command (`PUT /api/shadow`, docs/hardware.md).
    #[serde(default)]
    pub shadow: bool,
    /// The latest e-stop press and whether it still latches; `null`
    /// before the first. A reset names `seq`.
    pub estop: Option<EstopState>,
    /// Whether the automation token may start the controller on the robot
    /// (the operator armed it; every e-stop disarms it).
    #[serde(default)]
    pub automation: crate::protocol::control::AutomationReply,
    /// Why the recorder cannot write, while it cannot (`null` when it
    /// can or recording is off): the trial was stopped (or runs on
    /// unrecorded with `[recordings] on_failure = "continue"`) and a start
    /// is refused until a write succeeds again.
    #[serde(default)]
    pub recording_failed: Option<String>,
    /// Grid time (s) of the newest tick.
    pub t: f64,
    /// Link health.
    pub links: Links,
    /// The go1 backend's link counters (docs/hardware.md); absent on sim.
    // No `default`: serde reads a missing `Option` as `None` already,
    // without asking `H: Default`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hardware: Option<H>,
    /// Loop statistics.
    #[serde(rename = "loop")]
    pub loop_stats: LoopReply,
    /// Telemetry fan-out.
    pub telemetry: TelemetryReply,
    /// Open connections, their cap and why the server closed some.
    pub connections: ConnectionReport,
    /// The simulated person (sim backend only): who moves the object's
    /// end and how far the script is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sim: Option<SimReport>,
    /// Manual drive: the drive connection, its counters and limits.
    #[serde(default)]
    pub drive: crate::protocol::drive::DriveReport,
    /// The Foxglove WebSocket port (docs/foxglove.md); absent while off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub foxglove: Option<FoxgloveReply>,
    /// The robot's measured velocity-tracking lag against τ̂, and the
    /// warning while they differ by more than the tolerance
    /// (docs/hardware.md).
    #[serde(default)]
    pub lag: LagReport,
    /// The ROS 2 participant (docs/ros2.md); absent while off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ros2: Option<Ros2Reply>,
}

/// The ROS 2 participant's settings and figures.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Ros2Reply {
    /// The DDS domain.
    pub domain: u16,
    /// The namespace of Tandem's topics.
    pub namespace: String,
    /// The e-stop and stop topics are read (`--ros2-control`).
    pub control: bool,
    /// Samples written, every topic together.
    pub written: u64,
    /// Writes DDS refused.
    pub failed: u64,
    /// Loop records the participant lost while it lagged behind the
    /// telemetry broadcast (its topics then skipped a sample).
    pub lost_records: u64,
}

/// The Foxglove WebSocket port's figures.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct FoxgloveReply {
    /// Where it listens.
    pub listen: String,
    /// Parameter sets and services other than the e-stop are allowed.
    pub control: bool,
    /// Foxglove clients now.
    pub clients: usize,
    /// Message batches lagging Foxglove clients lost, all together (a
    /// batch is one pump flush: every channel's messages of its ticks).
    pub lost_messages: u64,
    /// Clients evicted for not reading, since start.
    pub evicted: u64,
}

/// Who moves the simulated object's end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SimPerson {
    /// The scripted person of the scenario (`POST /api/sim/scenario`).
    Scripted,
    /// An operator's hand force (`POST /api/sim/hand`, the dashboard's
    /// drag); no force while none is held.
    Operator,
}

/// The simulated person now.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct SimReport {
    /// Who moves the object's end.
    pub person: SimPerson,
    /// The scenario in force (the scripted person's move).
    pub scenario: crate::sim::ScenarioKind,
    /// Translate distance (m).
    pub distance_m: f64,
    /// Arc angle (deg).
    pub angle_deg: f64,
    /// The hand's wait before it moves (s).
    pub start_delay_s: f64,
    /// The hand's move time (s).
    pub move_time_s: f64,
    /// Time into the script (s); `null` while a scripted person waits for
    /// the next start (after a reset) and for an operator.
    pub script_s: Option<f64>,
    /// An operator's hand force is held now.
    pub hand_held: bool,
}

/// The latest e-stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct EstopState {
    /// Its number (what `POST /api/control/reset {"estop": N}` names).
    pub seq: u64,
    /// Who pressed it.
    pub source: EstopSource,
    /// The control state is still `estopped` by it.
    pub latched: bool,
}

/// Both links.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct Links {
    /// The robot link.
    pub robot: LinkStatus,
    /// The sensor link.
    pub sensor: LinkStatus,
}

/// The loop's statistics and real-time set-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LoopReply {
    /// Period (µs).
    pub period_us: f64,
    /// Figures since start.
    #[serde(flatten)]
    pub stats: LoopStatsSnapshot,
    /// SCHED_FIFO and memory locking.
    pub realtime: RealtimeReport,
}

/// What real-time support the control thread got.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct RealtimeReport {
    /// SCHED_FIFO priority granted (`null`: normal scheduling).
    pub fifo_priority: Option<u8>,
    /// `mlockall(MCL_CURRENT)` succeeded: every page mapped when the
    /// control thread started is locked; later allocations are not.
    pub memory_locked: bool,
    /// What was locked: the process's `VmLck` (KiB) right after the lock
    /// (`null` when nothing was locked or /proc could not tell).
    pub locked_kib: Option<u64>,
    /// Why something was not granted (logged once as a warning).
    pub warning: Option<String>,
}

/// Telemetry fan-out figures.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct TelemetryReply {
    /// WebSocket clients now.
    pub clients: usize,
    /// Messages lagging clients lost, all together.
    pub lost_messages: u64,
    /// Clients evicted for not reading, since start.
    pub evicted: u64,
}

/// The counters of `connections`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct ConnectionReport {
    /// HTTP and WebSocket connections open now.
    pub open: usize,
    /// The cap on open connections.
    pub max: usize,
    /// The process's descriptor limit (soft, after raising it).
    pub descriptor_limit: u64,
    /// Connections accepted since start.
    pub accepted: u64,
    /// Idle or mid-head connections closed to make room at the cap.
    pub evicted_idle: u64,
    /// Connections with a request in progress closed to make room.
    pub evicted_busy: u64,
    /// Newcomers closed at once because nothing could give way.
    pub refused: u64,
    /// Connections closed for not completing a request head in time.
    pub header_timeouts: u64,
    /// Keep-alive connections closed after the idle timeout.
    pub idle_timeouts: u64,
    /// Failed accepts (e.g. EMFILE), each followed by a short back-off.
    pub accept_errors: u64,
}

/// The body of `GET /api/health` (no token needed).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
pub struct HealthReply {
    /// Always `ok`.
    pub status: String,
    /// The server's version.
    pub version: String,
}
