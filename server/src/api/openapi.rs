//! `GET /api/openapi.json`: a hand-maintained OpenAPI 3.1 document, checked
//! by a test against [`super::ROUTES`].

use axum::http::header::CONTENT_TYPE;
use axum::response::IntoResponse;

/// The document.
pub const OPENAPI_JSON: &str = include_str!("openapi.json");

/// Serves it.
pub async fn document() -> impl IntoResponse {
    ([(CONTENT_TYPE, "application/json")], OPENAPI_JSON)
}
