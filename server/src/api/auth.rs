//! Bearer-token authentication: `Authorization: Bearer <token>` or, for
//! browsers and the WebSocket, `?token=<token>`. A bad token is 401 and
//! reaches no handler.

use axum::extract::{Request, State};
use axum::http::header::AUTHORIZATION;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::error::ApiError;

/// Compares in time independent of where the strings differ.
fn same(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Whether the request carries `token`.
#[must_use]
pub fn authorized(req: &Request, token: &str) -> bool {
    let header = req
        .headers()
        .get(AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "));
    if let Some(given) = header {
        return same(given.trim().as_bytes(), token.as_bytes());
    }
    req.uri().query().is_some_and(|q| {
        q.split('&')
            .filter_map(|pair| pair.strip_prefix("token="))
            .any(|given| same(given.as_bytes(), token.as_bytes()))
    })
}

/// Middleware on every route but `/api/health` and the page shell.
pub async fn require_token(State(state): State<AppState>, req: Request, next: Next) -> Response {
    if authorized(&req, &state.token) {
        next.run(req).await
    } else {
        ApiError::Unauthorized.into_response()
    }
}
