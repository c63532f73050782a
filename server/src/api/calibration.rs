//! `POST /api/calibration/record` (go1 backend): records the MIGHTY's raw
//! pressures for `duration_s` and answers with them as CSV
//! (`time(sec),p3,p4,p5,p1,p2`), the input of `tandem calibrate`.

use std::time::Duration;

use axum::body::Bytes;
use axum::extract::State;
use axum::http::header::CONTENT_TYPE;
use axum::response::{IntoResponse, Response};
use tandem_core::mighty::pressure_csv::PressureCsvWriter;
use tandem_core::protocol::recordings::RecordRequest;

use std::sync::Arc;

use super::error::ApiError;
use super::state::Books;
use crate::links::pressure_recorder::{PressureRecorder, Recording};
use crate::live::Live;

/// Longest recording one request may ask for (s).
pub const MAX_RECORD_S: f64 = 600.0;

/// Ends the recording however the handler ends (a client that hangs up
/// drops the future, and the next request must not find it busy).
struct Finish<'a>(&'a PressureRecorder);

impl Drop for Finish<'_> {
    fn drop(&mut self) {
        let _ = self.0.finish();
    }
}

fn csv(recording: &Recording) -> Result<Vec<u8>, ApiError> {
    let failed = |_| ApiError::Unavailable {
        message: "could not format the recording",
    };
    let mut w = PressureCsvWriter::new(Vec::new()).map_err(failed)?;
    for (t_s, p) in &recording.samples {
        w.write(*t_s, p).map_err(failed)?;
    }
    w.into_inner().map_err(failed)
}

/// Records for `duration_s`, then returns the CSV. Headers
/// `x-tandem-samples` and `x-tandem-dropped` count what it holds.
pub async fn record(
    State(books): State<Arc<Books>>,
    State(live): State<Arc<Live>>,
    body: Bytes,
) -> Result<Response, ApiError> {
    let recorder = match (&books.hardware, &books.go2) {
        (Some(h), _) => Arc::clone(&h.recorder),
        (None, Some(g)) => Arc::clone(&g.recorder),
        (None, None) => {
            return Err(ApiError::Conflict {
                message: format!(
                    "the {} backend has no pressure sensor to record",
                    live.backend.as_str()
                ),
                rule: "only with a robot backend (--backend go1 or go2)".to_owned(),
            });
        }
    };
    let req: RecordRequest = serde_json::from_slice(&body).map_err(|e| ApiError::bad_json(&e))?;
    if !(req.duration_s.is_finite() && req.duration_s > 0.0 && req.duration_s <= MAX_RECORD_S) {
        return Err(ApiError::invalid(
            "duration_s",
            "must be finite, > 0 and ≤ 600 s",
        ));
    }
    let recorder = &*recorder;
    recorder.start().map_err(|busy| ApiError::Conflict {
        message: busy.to_string(),
        rule: "one recording at a time".to_owned(),
    })?;
    let guard = Finish(recorder);
    tokio::time::sleep(Duration::from_secs_f64(req.duration_s)).await;
    let recording = recorder.finish();
    drop(guard);
    let body = csv(&recording)?;
    Ok((
        [
            (CONTENT_TYPE, "text/csv".to_owned()),
            (
                axum::http::HeaderName::from_static("x-tandem-samples"),
                recording.samples.len().to_string(),
            ),
            (
                axum::http::HeaderName::from_static("x-tandem-dropped"),
                recording.dropped.to_string(),
            ),
        ],
        body,
    )
        .into_response())
}
