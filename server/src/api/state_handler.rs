//! The handler of `GET /api/state`: backend, control state, BAP and
//! damping mode, the parameters, link health, the loop's statistics and
//! the telemetry fan-out, as [`StateReply`] (`tandem_core::protocol`).

use std::sync::atomic::Ordering;

use axum::Json;
use axum::extract::State;
use tandem_core::control::ControlMode;
use tandem_core::protocol::state::{
    Backend, EstopState, Links, LoopReply, StateReply, TelemetryReply,
};

use super::AppState;
use super::error::ApiError;
use crate::backend::BackendKind;
use crate::backend::go1_status::HardwareReport;

/// The wire name of the backend the server runs.
pub(super) fn wire_backend(kind: BackendKind) -> Backend {
    match kind {
        BackendKind::Sim => Backend::Sim,
        BackendKind::Go1 => Backend::Go1,
    }
}

/// The server's state now.
pub async fn get_state(
    State(state): State<AppState>,
) -> Result<Json<StateReply<HardwareReport>>, ApiError> {
    // The set the loop published as applied (it owns the parameters).
    let params = state.board.applied_params().params;
    let latest = state.board.latest();
    let record = latest.unwrap_or_default();
    let hardware = state.hardware.as_ref().map(|h| h.status.report());
    Ok(Json(StateReply {
        backend: wire_backend(state.backend),
        control: record.control,
        bap: latest.map_or(params.bap, |r| r.bap),
        damping_mode: latest.map_or(params.damping_mode, |r| r.damping_mode),
        params,
        detached: record.detached,
        estop: record.estop.map(|p| EstopState {
            seq: p.seq,
            source: p.source,
            latched: record.control == ControlMode::Estopped,
        }),
        automation: super::control::automation_reply(&state),
        recording_failed: state.recorder.as_ref().and_then(|r| r.health().failure()),
        t: record.t,
        links: Links {
            robot: record.robot_link,
            sensor: record.sensor_link,
        },
        hardware,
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
        sim: state
            .sim
            .as_ref()
            .map(crate::backend::sim::SimHandle::report),
        drive: {
            let d = &state.drive;
            tandem_core::protocol::drive::DriveReport {
                held: d.is_held(),
                accepted: d.accepted.load(Ordering::Relaxed),
                refused: d.refused.load(Ordering::Relaxed),
                refused_connections: d.refused_connections.load(Ordering::Relaxed),
                slot_timeouts: d.slot_timeouts.load(Ordering::Relaxed),
                v_max_xy: state.drive_limits.v_max_xy,
                omega_max: state.drive_limits.omega_max,
                lease_ms: state.drive_limits.lease_ms,
            }
        },
        foxglove: state.foxglove.report(),
    }))
}
