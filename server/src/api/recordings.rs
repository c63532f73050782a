//! `/api/recordings`: the trials the recorder wrote, and their files.

use axum::Json;
use axum::extract::{Path, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::error::ApiError;
use crate::recorder::{is_recording_file, list_recordings};

/// `GET /api/recordings`: `{"dir", "recordings": [{name, csv_bytes,
/// mcap_bytes, files}], "dropped"}`.
pub async fn list(State(state): State<AppState>) -> Result<Json<serde_json::Value>, ApiError> {
    let Some(dir) = state.recordings_dir.clone() else {
        return Ok(Json(
            serde_json::json!({ "dir": null, "recordings": [], "dropped": 0 }),
        ));
    };
    let listing = tokio::task::spawn_blocking(move || list_recordings(&dir).map(|l| (dir, l)))
        .await
        .ok()
        .and_then(Result::ok)
        .ok_or(ApiError::Unavailable {
            message: "the recordings directory could not be read",
        })?;
    let dropped = state
        .recorder
        .as_ref()
        .map_or(0, crate::recorder::RecorderHandle::dropped);
    Ok(Json(serde_json::json!({
        "dir": listing.0.display().to_string(),
        "recordings": listing.1,
        "dropped": dropped,
    })))
}

/// `GET /api/recordings/{name}.csv|.mcap|.events.jsonl`.
pub async fn file(
    State(state): State<AppState>,
    Path(file): Path<String>,
) -> Result<Response, ApiError> {
    let dir = state.recordings_dir.clone().ok_or(ApiError::NotFound)?;
    if !is_recording_file(&file) {
        return Err(ApiError::NotFound);
    }
    let kind = if file.ends_with(".csv") {
        "text/csv; charset=utf-8"
    } else if file.ends_with(".mcap") {
        "application/octet-stream"
    } else {
        "application/x-ndjson"
    };
    let path = dir.join(&file);
    let bytes = tokio::task::spawn_blocking(move || std::fs::read(path))
        .await
        .ok()
        .and_then(Result::ok)
        .ok_or(ApiError::NotFound)?;
    Ok(([(header::CONTENT_TYPE, kind)], bytes).into_response())
}
