//! `/api/recordings`: the trials the recorder wrote, and their files,
//! streamed from disk (never read whole into memory; an hour's
//! MCAP is hundreds of MB).

use std::io::{BufReader, Read};

use axum::Json;
use axum::extract::{Path, Query, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use tandem_core::logs::columns::{AuthorsExport, ColumnSet, ProjectError};
use tandem_core::protocol::recordings::RecordingList;

use std::sync::Arc;

use super::download;
use super::error::ApiError;
use super::state::Recordings;
use crate::recorder::{is_recording_file, list_recordings};

/// `GET /api/recordings`: [`RecordingList`], `{"dir", "recordings":
/// [{name, csv_bytes, mcap_bytes, files}], "dropped"}`.
pub async fn list(State(rec): State<Arc<Recordings>>) -> Result<Json<RecordingList>, ApiError> {
    let Some(dir) = rec.dir.clone() else {
        return Ok(Json(RecordingList::default()));
    };
    let listing = tokio::task::spawn_blocking(move || list_recordings(&dir).map(|l| (dir, l)))
        .await
        .ok()
        .and_then(Result::ok)
        .ok_or(ApiError::Unavailable {
            message: "the recordings directory could not be read",
        })?;
    let dropped = rec
        .recorder
        .as_ref()
        .map_or(0, crate::recorder::RecorderHandle::dropped);
    Ok(Json(RecordingList {
        dir: Some(listing.0.display().to_string()),
        recordings: listing.1,
        dropped,
    }))
}

/// The rule of the `columns` query.
const COLUMNS_RULE: &str = "must be `authors` (the authors' 18 columns, in order) or `all` \
     (the file as it is), given at most once";

/// Which columns a download asks for: `?columns=authors|all`; absent is
/// `all`. Other query keys (`token`) are not this handler's.
///
/// # Errors
/// 422 naming `columns` for another value or a repeated key.
fn columns_query(query: &[(String, String)]) -> Result<ColumnSet, ApiError> {
    let mut given = query.iter().filter(|(k, _)| k == "columns");
    let set = match given.next() {
        None => ColumnSet::All,
        Some((_, v)) => {
            ColumnSet::parse(v).ok_or_else(|| ApiError::invalid("columns", COLUMNS_RULE))?
        }
    };
    if given.next().is_some() {
        return Err(ApiError::invalid("columns", COLUMNS_RULE));
    }
    Ok(set)
}

/// `GET /api/recordings/{name}.csv|.mcap|.events.jsonl`: the file as long
/// as it was when opened (`Content-Length`; a trial still being written
/// grows past it), in 64 KiB chunks. 503 when
/// [`download::MAX_DOWNLOADS`] downloads are already running.
///
/// `?columns=authors` (a `.csv` only) gives exactly the authors' 18 columns
/// of DESIGN §6, in order, each cell's text unchanged, projected line by
/// line as it streams (chunked, no `Content-Length`); `all` or no
/// `columns` is the file as it is. Another value is a 422 naming `columns`.
pub async fn file(
    State(rec): State<Arc<Recordings>>,
    Path(file): Path<String>,
    Query(query): Query<Vec<(String, String)>>,
) -> Result<Response, ApiError> {
    let dir = rec.dir.clone().ok_or(ApiError::NotFound)?;
    // A bare trial name: its NAME.trial.json, parsed (docs/trials.md).
    let trial_json = format!("{file}.trial.json");
    if !file.contains('.') && is_recording_file(&trial_json) {
        let path = dir.join(trial_json);
        let record = tokio::task::spawn_blocking(move || crate::recorder::read_trial_json(&path))
            .await
            .ok()
            .and_then(Result::ok)
            .ok_or(ApiError::NotFound)?;
        return Ok(Json(record).into_response());
    }
    if !is_recording_file(&file) {
        return Err(ApiError::NotFound);
    }
    let columns = columns_query(&query)?;
    if columns == ColumnSet::Authors {
        if !file.ends_with(".csv") {
            return Err(ApiError::invalid(
                "columns",
                "`authors` applies to a trial's `.csv` only",
            ));
        }
        return authors_csv(&rec, dir.join(&file)).await;
    }
    let kind = if file.ends_with(".csv") {
        "text/csv; charset=utf-8"
    } else if file.ends_with(".mcap") {
        "application/octet-stream"
    } else if file.ends_with(".json") {
        "application/json"
    } else {
        "application/x-ndjson"
    };
    let path = dir.join(&file);
    let permit = download::permit(&rec.downloads)?;
    let (opened, len) = tokio::task::spawn_blocking(move || {
        let f = crate::recorder::open_regular(&path)?;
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

/// The authors' columns of the trial CSV at `path`, streamed: the header is
/// read and checked before the answer (a CSV without them is a 422), then
/// each line of the file as long as it was when opened is projected on the
/// download's blocking thread.
async fn authors_csv(rec: &Recordings, path: std::path::PathBuf) -> Result<Response, ApiError> {
    let permit = download::permit(&rec.downloads)?;
    let opened = tokio::task::spawn_blocking(move || {
        let f = crate::recorder::open_regular(&path)?;
        let len = f.metadata()?.len();
        Ok::<_, std::io::Error>(AuthorsExport::new(BufReader::with_capacity(
            download::CHUNK_BYTES,
            f.take(len),
        )))
    })
    .await
    .ok()
    .and_then(Result::ok)
    .ok_or(ApiError::NotFound)?;
    let export = opened.map_err(|e| match e {
        ProjectError::MissingColumn { column } => ApiError::invalid(
            "columns",
            &format!("`authors` needs the column `{column}`, which this file lacks"),
        ),
        _ => ApiError::invalid("columns", "`authors` needs the file's header line"),
    })?;
    let body = download::blocking_body(permit, move |out| {
        export.write_to(out).map(|_| ()).map_err(|e| match e {
            ProjectError::Io(e) => e,
            other => std::io::Error::other(other.to_string()),
        })
    });
    Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], body).into_response())
}
