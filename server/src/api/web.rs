//! The dashboard page and its wasm bundle at `/` (the router's fallback for
//! GET and HEAD): whatever files the binary handed the server
//! ([`PageFiles`], tandem-web's embedded bundle in `tandem serve`), served
//! gzipped to clients that accept it (all browsers), `.wasm` as
//! `application/wasm` (needed by `WebAssembly.instantiateStreaming`),
//! revalidated by ETag. No token: the page holds no data and reads
//! `?token=` from its own URL. A server given no page (tests, benches)
//! answers the API's 404 here, so this crate never builds the UI to wasm.

use std::io::Read;

use axum::Extension;
use axum::body::Body;
use axum::http::{HeaderMap, HeaderValue, Method, StatusCode, Uri, header};
use axum::response::{IntoResponse, Response};

use super::error::ApiError;

/// One file of the page, as the binary hands it over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PageFile {
    /// `Content-Type`.
    pub mime: &'static str,
    /// A strong `ETag` of the content, quotes included.
    pub etag: &'static str,
    /// Uncompressed size (bytes).
    pub size: usize,
    /// The content, gzipped (served as is with `Content-Encoding: gzip`).
    pub gzip: &'static [u8],
}

/// The file served at a URL path (`/` is the page itself; a query string
/// is ignored), or `None` (404). A plain function, so the page costs the
/// handlers nothing to share.
pub type PageFiles = fn(&str) -> Option<PageFile>;

/// Serves a file of the page (if the server was given one), or the API's 404.
pub async fn static_file(
    page: Option<Extension<PageFiles>>,
    method: Method,
    uri: Uri,
    headers: HeaderMap,
) -> Response {
    let Some(file) = page
        .filter(|_| method == Method::GET || method == Method::HEAD)
        .and_then(|Extension(files)| files(uri.path()))
    else {
        return ApiError::NotFound.into_response();
    };
    let mut response = Response::builder()
        .header(header::CONTENT_TYPE, file.mime)
        .header(header::ETAG, file.etag)
        // Rebuilds change the bundle: always revalidate (a 304 is cheap).
        .header(header::CACHE_CONTROL, "no-cache")
        .header(header::VARY, "Accept-Encoding");
    let unchanged = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|tags| tags.split(',').any(|t| t.trim() == file.etag));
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
        Body::from(file.gzip)
    } else {
        Body::from(decompressed(&file))
    };
    let body = if method == Method::HEAD {
        Body::empty()
    } else {
        body
    };
    response.body(body).unwrap_or_default()
}

/// The content uncompressed, for the rare client that does not accept
/// gzip; empty if the bytes are not gzip (the binary's bundle always is).
fn decompressed(file: &PageFile) -> Vec<u8> {
    let mut out = Vec::with_capacity(file.size);
    if flate2::read::GzDecoder::new(file.gzip)
        .read_to_end(&mut out)
        .is_err()
    {
        out.clear();
    }
    out
}

#[cfg(test)]
#[path = "web_tests.rs"]
mod tests;
