//! `POST /api/calibration/bap`: the predictive BAP's ŝ, b̂
//! fitted to a recorded trial's log by the same code and rules as `tandem
//! calibrate bap` ([`tandem_core::barrier::calibration_log`]), so a script can
//! calibrate without a shell on the server. It reads a file and answers;
//! it changes no parameter: applying the patch is a `PATCH /api/params`.

use axum::Json;
use axum::body::Bytes;
use axum::extract::State;
use tandem_core::barrier::calibration_log::{LogFitError, fit_log, safe_side};
use tandem_core::logs::format::LogReadError;
use tandem_core::params::ParamsPatch;
use tandem_core::protocol::recordings::{BapFitReply, BapFitRequest, BapPatch};

use super::error::ApiError;
use super::state::Recordings;
use crate::operator::Operator;
use crate::recorder::is_recording_file;

/// The rule of `trial`.
const TRIAL_RULE: &str = "must name a recorded trial (`GET /api/recordings`)";

/// Fits at once, at most. A fit reads its log in one pass holding one row
/// (eight at once of an hour's log, held whole, took the server from
/// 42 MB to 2.7 GB), but each takes a core for seconds: a request beyond
/// them is a 503, never a queue.
pub const MAX_FITS: usize = 2;

fn refused(e: &LogFitError) -> ApiError {
    match e {
        LogFitError::TauHat(rule) => ApiError::invalid("tau_hat", rule),
        LogFitError::Read(LogReadError::MissingColumn { column }) => {
            ApiError::invalid("trial", &format!("its log must have the column `{column}`"))
        }
        LogFitError::Read(other) => {
            ApiError::invalid("trial", &format!("its log could not be read: {other}"))
        }
        LogFitError::Fit(fit) => ApiError::invalid("trial", &fit.to_string()),
        LogFitError::Refused { fit, refusal } => ApiError::invalid(
            refusal.field,
            &format!(
                "{} (the fit: s_hat = {:.1} N/rad, b_hat = {:.2} N·s/rad, R² = {:.3}; nothing to apply)",
                refusal.rule, fit.s_hat, fit.b_hat, fit.r_squared
            ),
        ),
    }
}

/// Fits the trial named in the body; 200 with [`BapFitReply`], or 422
/// naming `trial`, `tau_hat`, `s_hat`, `b_hat` or `r_squared` and the rule
/// the request or the fit broke. With `apply`, the patch goes through
/// [`Operator::patch_params`] (the envelopes of `PATCH /api/params`).
pub async fn fit(
    State(rec): State<std::sync::Arc<Recordings>>,
    State(op): State<std::sync::Arc<Operator>>,
    body: Bytes,
) -> Result<Json<BapFitReply>, ApiError> {
    let req: BapFitRequest = serde_json::from_slice(&body).map_err(|e| ApiError::bad_json(&e))?;
    let dir = rec.dir.clone().ok_or_else(|| ApiError::Conflict {
        message: "recording is off: there is no trial to fit".to_owned(),
        rule: "start the server with --recordings DIR".to_owned(),
    })?;
    let file = format!("{}.csv", req.trial);
    if !is_recording_file(&file) {
        return Err(ApiError::invalid("trial", TRIAL_RULE));
    }
    let path = dir.join(file);
    let tau_hat = req.tau_hat;
    let permit = std::sync::Arc::clone(&rec.fits)
        .try_acquire_owned()
        .map_err(|_| ApiError::Unavailable {
            message: "two BAP fits run now (each holds its whole log in memory): try again when one has answered",
        })?;
    let fitted = tokio::task::spawn_blocking(move || {
        let _permit = permit;
        let log = crate::recorder::open_regular(&path).ok()?;
        Some(fit_log(std::io::BufReader::new(log), tau_hat))
    })
    .await
    .ok()
    .flatten()
    .ok_or_else(|| ApiError::invalid("trial", TRIAL_RULE))?;
    let done = fitted.map_err(|e| refused(&e))?;
    let (s_hat, b_hat) = safe_side(&done.fit);
    let patch = BapPatch {
        s_hat,
        b_hat,
        tau_hat: done.fit.tau_hat,
    };
    let applied = if req.apply {
        let p = ParamsPatch {
            s_hat: Some(patch.s_hat),
            b_hat: Some(patch.b_hat),
            tau_hat: Some(patch.tau_hat),
            ..ParamsPatch::default()
        };
        Some(op.patch_params(&p).await?)
    } else {
        None
    };
    Ok(Json(BapFitReply {
        trial: req.trial,
        samples: done.fit.samples,
        ticks: done.ticks,
        r_squared: done.fit.r_squared,
        estimate: [done.fit.s_hat, done.fit.b_hat],
        standard_errors: done.fit.standard_errors,
        patch,
        applied,
    }))
}
