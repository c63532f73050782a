//! `/api/experiments`: scripted batches of simulated runs. A batch
//! is validated whole (422 names the run index and the field), answered 202
//! at once, and executed by the experiment workers, never the control thread.
//! A batch may also be a `population` with `n`: expanded here by
//! tandem-core into one run per person, its report then carries the people
//! and the summary.

use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use tandem_core::protocol::experiments::{BatchAccepted, BatchRequest, RunErrorBody};

use std::sync::Arc;

use super::download;
use super::error::{ApiError, serde_rule};
use super::state::Experiments;
use tandem_core::sim::population::expand;

use crate::experiments::{BatchError, BatchReport, MAX_RUNS_PER_BATCH, RunLogError, write_run_log};

/// 422 naming the run and the field.
fn invalid_run(run: Option<usize>, field: &str, rule: &str) -> Response {
    let error = match run {
        Some(k) => format!("run {k}: invalid `{field}`: {rule}"),
        None => format!("invalid `{field}`: {rule}"),
    };
    let body = RunErrorBody {
        error,
        run,
        field: field.to_owned(),
        rule: rule.to_owned(),
    };
    (StatusCode::UNPROCESSABLE_ENTITY, Json(body)).into_response()
}

/// Splits a serde path such as `runs[3].params.k1` into (3, `params.k1`).
fn split_run_path(path: &str) -> (Option<usize>, String) {
    let Some(rest) = path.strip_prefix("runs[") else {
        return (None, path.to_owned());
    };
    let Some((index, field)) = rest.split_once(']') else {
        return (None, path.to_owned());
    };
    let field = field.trim_start_matches('.');
    (
        index.parse().ok(),
        if field.is_empty() {
            "runs".into()
        } else {
            field.to_owned()
        },
    )
}

/// `POST /api/experiments`: 202 `{"id": …}`, or 400 for malformed JSON,
/// 422 naming the run index and field for anything a run gets wrong.
pub async fn submit(State(ex): State<Arc<Experiments>>, body: Bytes) -> Response {
    let de = &mut serde_json::Deserializer::from_slice(&body);
    let request: BatchRequest = match serde_path_to_error::deserialize(de) {
        Ok(r) => r,
        Err(e) => {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if inner.is_syntax() || inner.is_eof() || path == "." {
                return ApiError::bad_json(&inner).into_response();
            }
            let (run, field) = split_run_path(&path);
            let message = inner.to_string();
            let rule = serde_rule(&inner);
            // An unknown key is named by serde in the message, not the path.
            let field = match message
                .split_once("unknown field `")
                .and_then(|(_, r)| r.split_once('`'))
            {
                Some((name, _)) if field == "runs" || path.ends_with(name) => name.to_owned(),
                Some((name, _)) => format!("{field}.{name}"),
                None => field,
            };
            return invalid_run(run, &field, &rule);
        }
    };
    let submitted = match &request.population {
        None if request.n.is_some() || request.params.is_some() || request.bap.is_some() => {
            let field = if request.n.is_some() {
                "n"
            } else if request.params.is_some() {
                "params"
            } else {
                "bap"
            };
            return invalid_run(None, field, "is only allowed with `population`");
        }
        None => ex.store.submit(&request.runs),
        Some(_) if !request.runs.is_empty() => {
            return invalid_run(None, "runs", "must be absent with `population`");
        }
        Some(spec) => {
            let Some(n) = request.n else {
                return invalid_run(None, "n", "is required with `population`");
            };
            if n > MAX_RUNS_PER_BATCH {
                return invalid_run(None, "n", "must be at most 10000 (a batch's runs)");
            }
            let params = request.params.unwrap_or_default();
            let people = match expand(spec, n, &params, request.bap) {
                Ok(people) => people,
                Err(e) => {
                    // Fields of the spec are named inside `population`.
                    let field = if e.field == "n" || e.field.starts_with("params.") {
                        e.field
                    } else {
                        format!("population.{}", e.field)
                    };
                    return invalid_run(None, &field, e.rule);
                }
            };
            let specs: Vec<_> = people.iter().map(|p| p.spec).collect();
            let draws = people.iter().map(|p| p.draws).collect();
            ex.store.submit_with_people(&specs, Some(draws))
        }
    };
    match submitted {
        Ok(id) => (StatusCode::ACCEPTED, Json(BatchAccepted { id })).into_response(),
        Err(BatchError::Run { run, field, rule }) => invalid_run(Some(run), &field, rule),
        Err(BatchError::Batch { rule }) => invalid_run(None, "runs", rule),
    }
}

/// `GET /api/experiments/{id}`.
pub async fn report(
    State(ex): State<Arc<Experiments>>,
    Path(id): Path<String>,
) -> Result<Json<BatchReport>, ApiError> {
    ex.store.report(&id).map(Json).ok_or(ApiError::NotFound)
}

/// `DELETE /api/experiments/{id}`: no further run starts; the report.
pub async fn cancel(
    State(ex): State<Arc<Experiments>>,
    Path(id): Path<String>,
) -> Result<Json<BatchReport>, ApiError> {
    if !ex.store.cancel(&id) {
        return Err(ApiError::NotFound);
    }
    ex.store.report(&id).map(Json).ok_or(ApiError::NotFound)
}

/// `GET /api/experiments/{id}/runs/{k}.csv`: the run's log CSV,
/// regenerated (bit for bit: runs are deterministic) on a blocking thread
/// and streamed as it is made (chunked; see `super::download`), so the
/// request holds a few hundred KiB however long the run. 503 when
/// [`download::MAX_DOWNLOADS`] downloads are already running.
pub async fn run_csv(
    State(ex): State<Arc<Experiments>>,
    Path((id, file)): Path<(String, String)>,
) -> Result<Response, ApiError> {
    let k: usize = file
        .strip_suffix(".csv")
        .and_then(|k| k.parse().ok())
        .ok_or(ApiError::NotFound)?;
    let (scenario, params) = ex.store.run_inputs(&id, k).ok_or(ApiError::NotFound)?;
    let permit = download::permit(&ex.downloads)?;
    let body = download::blocking_body(permit, move |out| {
        match write_run_log(&scenario, params, out) {
            Ok(_) => Ok(()),
            Err(RunLogError::Io(e)) => Err(e),
            Err(e @ RunLogError::Sim(_)) => Err(std::io::Error::other(e)),
        }
    });
    Ok(([(header::CONTENT_TYPE, "text/csv; charset=utf-8")], body).into_response())
}

#[cfg(test)]
mod tests {
    use super::split_run_path;

    #[test]
    fn paths_split_into_run_and_field() {
        assert_eq!(
            split_run_path("runs[3].params.k1"),
            (Some(3), "params.k1".into())
        );
        assert_eq!(split_run_path("runs[0]"), (Some(0), "runs".into()));
        assert_eq!(split_run_path("runs"), (None, "runs".into()));
    }
}
