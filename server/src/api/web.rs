//! The dashboard page and its wasm bundle at `/` (the router's fallback for
//! GET and HEAD): files embedded by tandem-web, served gzipped to clients
//! that accept it (all browsers), `.wasm` as `application/wasm` (needed by
//! `WebAssembly.instantiateStreaming`), revalidated by ETag. No token: the
//! page holds no data and reads `?token=` from its own URL.

use axum::body::Body;
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};

use super::error::ApiError;

/// Serves an embedded file, or the API's 404.
pub async fn static_file(method: Method, uri: Uri, headers: HeaderMap) -> Response {
    let Some(asset) = (method == Method::GET || method == Method::HEAD)
        .then(|| tandem_web::asset(uri.path()))
        .flatten()
    else {
        return ApiError::NotFound.into_response();
    };
    let mut response = Response::builder()
        .header(header::CONTENT_TYPE, asset.mime)
        .header(header::ETAG, asset.etag)
        // Rebuilds change the bundle: always revalidate (a 304 is cheap).
        .header(header::CACHE_CONTROL, "no-cache")
        .header(header::VARY, "Accept-Encoding");
    let unchanged = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|tags| tags.split(',').any(|t| t.trim() == asset.etag));
    if unchanged {
        response = response.status(StatusCode::NOT_MODIFIED);
        return response.body(Body::empty()).unwrap_or_default();
    }
    let gzip = headers
        .get(header::ACCEPT_ENCODING)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|e| e.trim().starts_with("gzip")));
    let body = if gzip {
        response = response.header(header::CONTENT_ENCODING, HeaderValue::from_static("gzip"));
        Body::from(asset.gzip)
    } else {
        Body::from(asset.decompressed())
    };
    let body = if method == Method::HEAD {
        Body::empty()
    } else {
        body
    };
    response.body(body).unwrap_or_default()
}
