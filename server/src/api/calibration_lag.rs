//! `POST /api/calibration/lag`: the robot's lag τ̂ measured from a
//! recorded back-and-forth drive ([`tandem_core::barrier::lag_fit`]; the
//! trial's MCAP read by [`crate::recorder::drive_log`]), as `tandem
//! calibrate lag` measures it. With `"apply": true` the fit's patch goes
//! through [`Operator::patch_params`], the same door and envelopes as
//! `PATCH /api/params`; a refused fit answers 422 and applies nothing.

use std::sync::Arc;

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::barrier::lag_fit::fit_lag;
use tandem_core::params::ParamsPatch;
use tandem_core::protocol::calibration::{LagFitReply, LagFitRequest};

use super::error::ApiError;
use super::state::Recordings;
use crate::operator::Operator;
use crate::recorder::drive_log::{DriveLogError, read_lag_ticks};
use crate::recorder::is_recording_file;

/// The rule of `trial`.
const TRIAL_RULE: &str = "must name a recorded trial (`GET /api/recordings`)";

/// Fits the trial named in the body; 200 with [`LagFitReply`] (and, with
/// `apply`, the set the loop applied), or 422 naming `trial` and the rule
/// the drive broke.
pub async fn fit(
    State(rec): State<Arc<Recordings>>,
    State(op): State<Arc<Operator>>,
    body: Bytes,
) -> Result<Json<LagFitReply>, ApiError> {
    let req: LagFitRequest = serde_json::from_slice(&body).map_err(|e| ApiError::bad_json(&e))?;
    let dir = rec.dir.clone().ok_or_else(|| ApiError::Conflict {
        message: "recording is off: there is no drive to fit".to_owned(),
        rule: "start the server with --recordings DIR".to_owned(),
    })?;
    let file = format!("{}.mcap", req.trial);
    if !is_recording_file(&file) {
        return Err(ApiError::invalid("trial", TRIAL_RULE));
    }
    let path = dir.join(file);
    // The BAP fits' permits: a fit takes a core for a moment; beyond
    // them a request is a 503, never a queue.
    let permit = Arc::clone(&rec.fits)
        .try_acquire_owned()
        .map_err(|_| ApiError::Unavailable {
            message: "two calibration fits run now: try again when one has answered",
        })?;
    let fitted = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        read_lag_ticks(&path).map(|ticks| (ticks.len(), fit_lag(&ticks)))
    })
    .await
    .map_err(|_| ApiError::invalid("trial", TRIAL_RULE))?;
    let (ticks, fit) = fitted.map_err(|e| match e {
        DriveLogError::Io(e) if e.kind() == std::io::ErrorKind::NotFound => {
            ApiError::invalid("trial", TRIAL_RULE)
        }
        other => ApiError::invalid("trial", &other.to_string()),
    })?;
    let fit = fit.map_err(|e| {
        ApiError::invalid(
            "trial",
            &format!("{e}; nothing to apply (docs/hardware.md, \"Calibrating the barrier\")"),
        )
    })?;
    let mut reply = LagFitReply::of(req.trial, ticks, &fit);
    if req.apply {
        let patch = ParamsPatch {
            tau_hat: Some(reply.patch.tau_hat),
            ..ParamsPatch::default()
        };
        reply.applied = Some(op.patch_params(&patch).await?);
    }
    Ok(Json(reply))
}
