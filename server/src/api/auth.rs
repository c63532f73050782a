//! Bearer-token authentication: `Authorization: Bearer <token>` or, for
//! browsers and the WebSocket, `?token=<token>`. A bad token is 401 and
//! reaches no handler. Two tokens, two roles
//! (`tandem_core::control::Role`): the operator's (the dashboard's URL, the
//! native console) and automation's (`--script-token`: scripts). The role
//! travels with the request as an extension, for the handlers whose rules
//! depend on who asks.

use axum::extract::{Request, State};
use axum::http::header::AUTHORIZATION;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use tandem_core::control::Role;

use super::error::ApiError;
use super::state::Tokens;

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

/// The role the request's token gives, if it carries one of the two.
#[must_use]
pub fn role_of(req: &Request, tokens: &Tokens) -> Option<Role> {
    if authorized(req, &tokens.operator) {
        Some(Role::Operator)
    } else if authorized(req, &tokens.script) {
        Some(Role::Automation)
    } else {
        None
    }
}

/// Middleware on every route but `/api/health` and the page shell.
pub async fn require_token(
    State(tokens): State<std::sync::Arc<Tokens>>,
    mut req: Request,
    next: Next,
) -> Response {
    match role_of(&req, &tokens) {
        Some(role) => {
            req.extensions_mut().insert(role);
            next.run(req).await
        }
        None => ApiError::Unauthorized.into_response(),
    }
}
