//! Two layers every route passes. Requests that change something must come
//! from no browser page or from an allowed one (403 for a foreign
//! `Origin`), and their bodies must be JSON (415 otherwise): a cross-site
//! `text/plain` or form POST, which a browser sends without a CORS
//! preflight, cannot drive the robot. And every error leaves as the JSON
//! error body, including the ones axum produces itself (413, 405,
//! extractor rejections).

use axum::body::{Body, HttpBody};
use axum::extract::{Request, State};
use axum::http::header::{CONTENT_LENGTH, CONTENT_TYPE, TRANSFER_ENCODING};
use axum::http::{HeaderMap, HeaderValue, Method};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use http_body_util::BodyExt;

use super::error::ApiError;
use crate::live::Live;
use crate::origin::origin_allowed;

/// The one route that acts on any body: an e-stop is never refused for
/// its body (DESIGN §8: the e-stop wins).
const ESTOP_PATH: &str = "/api/control/estop";

/// Error bodies longer than this are cut (axum's own texts are short).
const MAX_ERROR_TEXT: usize = 4096;

/// Whether a request carries a body (by its headers, or by what the body
/// itself says it holds).
fn has_body(req: &Request) -> bool {
    let headers: &HeaderMap = req.headers();
    let by_headers = headers.contains_key(TRANSFER_ENCODING)
        || headers
            .get(CONTENT_LENGTH)
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.trim().parse::<u64>().ok())
            .is_some_and(|n| n > 0);
    by_headers || HttpBody::size_hint(req.body()).exact() != Some(0)
}

/// Whether a Content-Type names JSON (`application/json`, any parameters).
#[must_use]
pub fn is_json(content_type: Option<&HeaderValue>) -> bool {
    content_type
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.split(';').next())
        .is_some_and(|mime| mime.trim().eq_ignore_ascii_case("application/json"))
}

/// 403 for a writing request from a foreign origin; 415 for a request
/// with a body that is not `application/json`. The e-stop is exempt from
/// both: stopping the robot is never refused.
pub async fn browser_rules(
    State(live): State<std::sync::Arc<Live>>,
    req: Request,
    next: Next,
) -> Response {
    let writes = !matches!(*req.method(), Method::GET | Method::HEAD | Method::OPTIONS);
    if writes
        && req.uri().path() != ESTOP_PATH
        && !origin_allowed(req.headers(), &live.allowed_origins)
    {
        return ApiError::Forbidden {
            message: "refused: a request that changes something from a foreign Origin \
                      (allowed: none, this server's own, or [server] allowed_origins)"
                .to_owned(),
        }
        .into_response();
    }
    if writes
        && req.uri().path() != ESTOP_PATH
        && has_body(&req)
        && !is_json(req.headers().get(CONTENT_TYPE))
    {
        let sent = req
            .headers()
            .get(CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .map_or_else(|| "none".to_owned(), |v| format!("`{v}`"));
        return ApiError::UnsupportedMediaType { sent }.into_response();
    }
    next.run(req).await
}

/// Rewrites any error response that is not already JSON into the JSON
/// error body, keeping its status and its text as `error`.
pub async fn json_errors(req: Request, next: Next) -> Response {
    let response = next.run(req).await;
    let status = response.status();
    if !(status.is_client_error() || status.is_server_error())
        || is_json(response.headers().get(CONTENT_TYPE))
    {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    let text = match body.collect().await {
        Ok(collected) => {
            let bytes = collected.to_bytes();
            let cut = bytes.len().min(MAX_ERROR_TEXT);
            String::from_utf8_lossy(&bytes[..cut]).trim().to_owned()
        }
        Err(_) => String::new(),
    };
    let error = if text.is_empty() {
        status.canonical_reason().unwrap_or("error").to_owned()
    } else {
        text
    };
    let body = tandem_core::protocol::error::ErrorBody {
        error,
        field: None,
        rule: None,
    };
    let json = serde_json::to_string(&body).unwrap_or_default();
    parts.headers.remove(CONTENT_LENGTH);
    parts
        .headers
        .insert(CONTENT_TYPE, HeaderValue::from_static("application/json"));
    Response::from_parts(parts, Body::from(json))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_content_types() {
        let v = |s: &'static str| HeaderValue::from_static(s);
        assert!(is_json(Some(&v("application/json"))));
        assert!(is_json(Some(&v("Application/JSON; charset=utf-8"))));
        assert!(!is_json(Some(&v("text/plain"))));
        assert!(!is_json(Some(&v("application/x-www-form-urlencoded"))));
        assert!(!is_json(None));
    }
}
