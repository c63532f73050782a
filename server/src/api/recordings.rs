//! `/api/recordings`: the trials the recorder wrote, and their files,
//! streamed from disk (issue 11: never read whole into memory; an hour's
//! MCAP is hundreds of MB).

use std::io::Read;

use axum::Json;
use axum::extract::{Path, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use tandem_core::protocol::recordings::RecordingList;

use super::AppState;
use super::download;
use super::error::ApiError;
use crate::recorder::{is_recording_file, list_recordings};

/// `GET /api/recordings`: [`RecordingList`], `{"dir", "recordings":
/// [{name, csv_bytes, mcap_bytes, files}], "dropped"}`.
pub async fn list(State(state): State<AppState>) -> Result<Json<RecordingList>, ApiError> {
    let Some(dir) = state.recordings_dir.clone() else {
        return Ok(Json(RecordingList::default()));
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
    Ok(Json(RecordingList {
        dir: Some(listing.0.display().to_string()),
        recordings: listing.1,
        dropped,
    }))
}

/// `GET /api/recordings/{name}.csv|.mcap|.events.jsonl`: the file as long
/// as it was when opened (`Content-Length`; a trial still being written
/// grows past it), in 64 KiB chunks. 503 when
/// [`download::MAX_DOWNLOADS`] downloads are already running.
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
    let permit = download::permit(&state.downloads)?;
    let (opened, len) = tokio::task::spawn_blocking(move || {
        let f = std::fs::File::open(path)?;
        let len = f.metadata()?.len();
        Ok::<_, std::io::Error>((f, len))
    })
    .await
    .ok()
    .and_then(Result::ok)
    .ok_or(ApiError::NotFound)?;
    let body = download::blocking_body(permit, move |out| {
        let copied = std::io::copy(&mut opened.take(len), out)?;
        if copied < len {
            return Err(std::io::Error::other("the file shrank while being sent"));
        }
        Ok(())
    });
    Ok((
        [
            (header::CONTENT_TYPE, kind.to_owned()),
            (header::CONTENT_LENGTH, len.to_string()),
        ],
        body,
    )
        .into_response())
}
