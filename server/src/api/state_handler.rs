//! `GET /api/state`: backend, control state, BAP and damping mode, the
//! parameters, link health, the loop's statistics and the telemetry fan-out.

use std::sync::atomic::Ordering;

use axum::Json;
use axum::extract::State;
use serde::Serialize;
use tandem_core::control::{ControlMode, EstopSource, LinkStatus};
use tandem_core::loop_stats::LoopStatsSnapshot;
use tandem_core::params::{DampingMode, Params};

use super::AppState;
use super::error::ApiError;
use crate::backend::BackendKind;
use crate::backend::go1_status::HardwareReport;
use crate::realtime::RealtimeReport;

/// The body of `GET /api/state`.
#[derive(Debug, Serialize)]
pub struct StateReply {
    /// `sim` | `go1`.
    pub backend: BackendKind,
    /// idle | running | estopped | detached.
    pub control: ControlMode,
    /// BAP on.
    pub bap: bool,
    /// variable | low | high.
    pub damping_mode: DampingMode,
    /// All parameters.
    pub params: Params,
    /// The object is off.
    pub detached: bool,
    /// The latest e-stop press (`seq`, `source`) and whether it is still
    /// latched; `null` before the first. A reset names `seq`.
    pub estop: Option<EstopReply>,
    /// Grid time (s) of the newest tick.
    pub t: f64,
    /// Link health.
    pub links: Links,
    /// The hardware links' counters (go1 backend only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hardware: Option<HardwareReport>,
    /// Loop statistics.
    #[serde(rename = "loop")]
    pub loop_stats: LoopReply,
    /// Fan-out.
    pub telemetry: TelemetryReply,
    /// Open connections, their cap and why the server closed some.
    pub connections: crate::http::ConnectionReport,
}

/// The latest e-stop.
#[derive(Debug, Serialize)]
pub struct EstopReply {
    /// Its number (what `POST /api/control/reset {"estop": N}` names).
    pub seq: u64,
    /// Who pressed it.
    pub source: EstopSource,
    /// The control state is still `estopped` by it.
    pub latched: bool,
}

/// Both links.
#[derive(Debug, Serialize)]
pub struct Links {
    /// The robot link.
    pub robot: LinkStatus,
    /// The sensor link.
    pub sensor: LinkStatus,
}

/// The loop's statistics and real-time set-up.
#[derive(Debug, Serialize)]
pub struct LoopReply {
    /// Period (µs).
    pub period_us: f64,
    /// Figures since start.
    #[serde(flatten)]
    pub stats: LoopStatsSnapshot,
    /// SCHED_FIFO and memory locking.
    pub realtime: RealtimeReport,
}

/// Fan-out figures.
#[derive(Debug, Serialize)]
pub struct TelemetryReply {
    /// WebSocket clients now.
    pub clients: usize,
    /// Messages lagging clients lost, all together.
    pub lost_messages: u64,
    /// Clients evicted for not reading (issue 11), since start.
    pub evicted: u64,
}

/// The server's state now.
pub async fn get_state(State(state): State<AppState>) -> Result<Json<StateReply>, ApiError> {
    let params = *state.params.lock().map_err(|_| ApiError::Unavailable {
        message: "parameters unavailable",
    })?;
    let latest = state.board.latest();
    let record = latest.unwrap_or_default();
    Ok(Json(StateReply {
        backend: state.backend,
        control: record.control,
        bap: latest.map_or(params.bap, |r| r.bap),
        damping_mode: latest.map_or(params.damping_mode, |r| r.damping_mode),
        params,
        detached: record.detached,
        estop: record.estop.map(|p| EstopReply {
            seq: p.seq,
            source: p.source,
            latched: record.control == ControlMode::Estopped,
        }),
        t: record.t,
        links: Links {
            robot: record.robot_link,
            sensor: record.sensor_link,
        },
        hardware: state.hardware.as_ref().map(|h| h.status.report()),
        loop_stats: LoopReply {
            period_us: state.period_s * 1e6,
            stats: state.board.stats(),
            realtime: state.realtime.clone(),
        },
        connections: state.connections.report(),
        telemetry: TelemetryReply {
            clients: state.clients.count(),
            lost_messages: state.lost_messages.load(Ordering::Relaxed),
            evicted: state.clients.evicted(),
        },
    }))
}
