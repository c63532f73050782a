//! The page handler serves exactly what it was given: gzip or plain, 304
//! on a matching ETag, headers only for HEAD, and the API's JSON 404 for
//! other methods, unknown files, or when no page was given at all.

use std::io::Write;
use std::sync::OnceLock;

use axum::Router;
use axum::body::Body;
use axum::http::{Request, StatusCode};
use http_body_util::BodyExt;
use tower::ServiceExt;

use super::*;

const HTML: &str = "<!doctype html><title>Tandem</title><canvas></canvas>";

fn gzipped() -> &'static [u8] {
    static GZIP: OnceLock<Vec<u8>> = OnceLock::new();
    GZIP.get_or_init(|| {
        let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        e.write_all(HTML.as_bytes()).expect("gzip");
        e.finish().expect("gzip")
    })
}

/// A one-file page: `/` and `/index.html`.
fn files(path: &str) -> Option<PageFile> {
    matches!(path, "/" | "/index.html").then(|| PageFile {
        mime: "text/html; charset=utf-8",
        etag: "\"abc\"",
        size: HTML.len(),
        gzip: gzipped(),
    })
}

fn app(page: Option<PageFiles>) -> Router {
    let app = Router::new().fallback(static_file);
    match page {
        Some(files) => app.layer(Extension(files)),
        None => app,
    }
}

async fn get(
    app: &Router,
    method: &str,
    uri: &str,
    headers: &[(&str, &str)],
) -> (StatusCode, HeaderMap, Vec<u8>) {
    let mut req = Request::builder().method(method).uri(uri);
    for (k, v) in headers {
        req = req.header(*k, *v);
    }
    let resp = app
        .clone()
        .oneshot(req.body(Body::empty()).expect("request"))
        .await
        .expect("infallible");
    let status = resp.status();
    let headers = resp.headers().clone();
    let body = resp.into_body().collect().await.expect("body").to_bytes();
    (status, headers, body.to_vec())
}

fn header<'a>(h: &'a HeaderMap, name: &str) -> Option<&'a str> {
    h.get(name).and_then(|v| v.to_str().ok())
}

#[tokio::test]
async fn the_given_page_is_served_gzipped_or_plain() {
    let app = app(Some(files));
    let (status, h, body) = get(&app, "GET", "/?token=t", &[("accept-encoding", "gzip, br")]).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(header(&h, "content-type"), Some("text/html; charset=utf-8"));
    assert_eq!(header(&h, "content-encoding"), Some("gzip"));
    assert_eq!(header(&h, "etag"), Some("\"abc\""));
    assert_eq!(header(&h, "cache-control"), Some("no-cache"));
    assert_eq!(body, gzipped());
    let (status, h, body) = get(&app, "GET", "/index.html", &[]).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(header(&h, "content-encoding"), None);
    assert_eq!(String::from_utf8(body).expect("utf-8"), HTML);
}

#[tokio::test]
async fn a_matching_etag_is_304_and_head_has_no_body() {
    let app = app(Some(files));
    let (status, _, body) = get(&app, "GET", "/", &[("if-none-match", "\"x\", \"abc\"")]).await;
    assert_eq!(status, StatusCode::NOT_MODIFIED);
    assert!(body.is_empty());
    let (status, h, body) = get(&app, "HEAD", "/", &[("accept-encoding", "gzip")]).await;
    assert_eq!(status, StatusCode::OK);
    assert_eq!(header(&h, "content-encoding"), Some("gzip"));
    assert!(body.is_empty());
}

#[tokio::test]
async fn no_page_other_files_and_other_methods_are_the_json_404() {
    for (app, method, uri) in [
        (app(None), "GET", "/"),
        (app(Some(files)), "GET", "/missing.js"),
        (app(Some(files)), "POST", "/"),
    ] {
        let (status, h, body) = get(&app, method, uri, &[]).await;
        assert_eq!(status, StatusCode::NOT_FOUND, "{method} {uri}");
        assert!(
            header(&h, "content-type").is_some_and(|t| t.starts_with("application/json")),
            "{method} {uri}: {h:?}"
        );
        let v: serde_json::Value = serde_json::from_slice(&body).expect("JSON body");
        assert!(v.is_object(), "{v}");
    }
}
