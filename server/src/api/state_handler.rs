//! The handler of `GET /api/state`: backend, control state, BAP and
//! damping mode, the parameters, link health, the loop's statistics and
//! the telemetry fan-out, as [`StateReply`] (`tandem_core::protocol`).

use std::sync::Arc;
use std::sync::atomic::Ordering;

use axum::Json;
use axum::extract::State;
use tandem_core::control::{ControlMode, LagReport};
use tandem_core::protocol::state::{
    Backend, EstopState, Links, LoopReply, StateReply, TelemetryReply,
};

use super::error::ApiError;
use super::state::{Books, Sockets};
use crate::backend::BackendKind;
use crate::backend::go2_status::LinksReport;
use crate::live::Live;
use crate::operator::Operator;

/// The wire name of the backend the server runs.
pub(super) fn wire_backend(kind: BackendKind) -> Backend {
    match kind {
        BackendKind::Sim => Backend::Sim,
        BackendKind::Go1 => Backend::Go1,
        BackendKind::Go2 => Backend::Go2,
        BackendKind::Ros2 => Backend::Ros2,
    }
}

/// The server's state now.
pub async fn get_state(
    State(op): State<Arc<Operator>>,
    State(live): State<Arc<Live>>,
    State(books): State<Arc<Books>>,
    State(sockets): State<Arc<Sockets>>,
) -> Result<Json<StateReply<LinksReport>>, ApiError> {
    // The set the loop published as applied (it owns the parameters).
    let params = live.board.applied_params().params;
    let latest = live.board.latest();
    let record = latest.unwrap_or_default();
    let hardware = match (&books.hardware, &books.go2) {
        (Some(h), _) => Some(LinksReport::Go1(h.status.report())),
        (None, Some(g)) => Some(LinksReport::Go2(g.status.report())),
        (None, None) => books
            .ros2_base
            .as_ref()
            .map(|b| LinksReport::Ros2(b.status.report())),
    };
    Ok(Json(StateReply {
        backend: wire_backend(live.backend),
        control: record.control,
        bap: latest.map_or(params.bap, |r| r.bap),
        damping_mode: latest.map_or(params.damping_mode, |r| r.damping_mode),
        params,
        detached: record.detached,
        shadow: record.shadow,
        estop: record.estop.map(|p| EstopState {
            seq: p.seq,
            source: p.source,
            latched: record.control == ControlMode::Estopped,
        }),
        automation: op.automation(),
        recording_failed: books.recorder.as_ref().and_then(|r| r.health().failure()),
        t: record.t,
        links: Links {
            robot: record.robot_link,
            sensor: record.sensor_link,
        },
        hardware,
        loop_stats: LoopReply {
            period_us: live.period_s * 1e6,
            stats: live.board.stats(),
            realtime: books.realtime.clone(),
        },
        connections: books.connections.report(),
        telemetry: TelemetryReply {
            clients: sockets.clients.count(),
            lost_messages: sockets.lost_messages.load(Ordering::Relaxed),
            evicted: sockets.clients.evicted(),
        },
        sim: op.sim_report(),
        drive: op.drive_report(),
        foxglove: books.foxglove.report(),
        lag: LagReport::judge(&live.board.lag(), params.tau_hat),
        ros2: books.ros2.report(),
    }))
}
