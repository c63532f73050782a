//! `GET /api/preflight` and `POST /api/preflight/override`: the server's
//! pre-flight (docs/hardware.md, "Pre-flight"). With a robot backend (go1,
//! go2) a GET
//! runs the checks against the server's own live links (a 3 s window; the
//! loop keeps sending what it sends, the stand command while stopped) and
//! files the verdict the Start gate reads; with the simulator there is
//! nothing to check and nothing held, so it answers the last run (none)
//! with `required: false`. The override is the operator's alone.

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::State;
use axum::{Extension, Json};
use tandem_core::control::Role;
use tandem_core::preflight::judge;
use tandem_core::protocol::preflight::{OverrideBody, PreflightReply};

use super::error::ApiError;
use super::state::Books;
use crate::live::Live;
use crate::operator::{Operator, body};
use crate::preflight::live::{LiveLinks, LiveRobot, host_of, measure};

/// The rate the MIGHTY is meant to send (DESIGN §4: the paper's 10 Hz).
pub const SENSOR_HZ: f64 = 10.0;

/// Runs the pre-flight on the live links (go1, go2) and answers the verdict.
pub async fn run(
    State(op): State<Arc<Operator>>,
    State(live): State<Arc<Live>>,
    State(books): State<Arc<Books>>,
) -> Result<Json<PreflightReply>, ApiError> {
    let links = match (&books.hardware, &books.go2) {
        (Some(h), _) => LiveLinks {
            robot: LiveRobot::Go1 {
                status: Arc::clone(&h.status),
                stand_mode: h.stand_mode,
                level_flag: h.level_flag,
            },
            recorder: Arc::clone(&h.recorder),
            calibration: h.calibration.clone(),
            sensor_hz: SENSOR_HZ,
        },
        (None, Some(g)) => LiveLinks {
            robot: LiveRobot::Go2 {
                status: Arc::clone(&g.status),
            },
            recorder: Arc::clone(&g.recorder),
            calibration: g.calibration.clone(),
            sensor_hz: SENSOR_HZ,
        },
        (None, None) => return Ok(Json(op.preflight())),
    };
    let stats = Arc::clone(&live.board);
    let period_us = live.period_s * 1e6;
    let realtime = books.realtime.clone();
    let measured = measure(&links, || {
        let s = stats.stats();
        // The loop's own figures since it started.
        #[allow(clippy::cast_precision_loss)] // ticks far below 2^52
        let seconds = s.ticks as f64 * period_us * 1e-6;
        host_of(&s, period_us, seconds, &realtime)
    })
    .await;
    Ok(Json(op.file_preflight(judge(&measured))))
}

/// The operator goes on without a failed check: `{"check", "reason"}`.
pub async fn override_check(
    State(op): State<Arc<Operator>>,
    Extension(role): Extension<Role>,
    body: Bytes,
) -> Result<Json<PreflightReply>, ApiError> {
    let req: OverrideBody = body::parse(&body)?;
    Ok(Json(op.override_preflight(role, req)?))
}
