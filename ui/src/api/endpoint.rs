//! Where the server is and how to authenticate: REST calls carry
//! `Authorization: Bearer T`; the WebSocket carries `?token=T`, since a
//! browser cannot set headers on a WebSocket.

/// A server base URL and its API token.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    base: String,
    token: String,
}

impl Endpoint {
    /// `base` is like `http://127.0.0.1:8080` (a trailing `/` is fine).
    #[must_use]
    pub fn new(base: &str, token: &str) -> Self {
        Self {
            base: base.trim_end_matches('/').to_owned(),
            token: token.to_owned(),
        }
    }

    /// The base URL without a trailing slash.
    #[must_use]
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The URL of a REST path such as `/api/state`.
    #[must_use]
    pub fn http_url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// The `Authorization` header value, if there is a token.
    #[must_use]
    pub fn authorization(&self) -> Option<String> {
        (!self.token.is_empty()).then(|| format!("Bearer {}", self.token))
    }

    /// The telemetry WebSocket URL (`ws://` or `wss://`), token in the query.
    #[must_use]
    pub fn telemetry_url(&self) -> String {
        let ws = if let Some(rest) = self.base.strip_prefix("https://") {
            format!("wss://{rest}")
        } else if let Some(rest) = self.base.strip_prefix("http://") {
            format!("ws://{rest}")
        } else {
            format!("ws://{}", self.base)
        };
        if self.token.is_empty() {
            format!("{ws}/ws/telemetry")
        } else {
            format!("{ws}/ws/telemetry?token={}", percent_encode(&self.token))
        }
    }
}

/// Percent-encodes all but the unreserved characters of RFC 3986.
fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~') {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls() {
        let e = Endpoint::new("http://127.0.0.1:8080/", "a b&c");
        assert_eq!(e.http_url("/api/state"), "http://127.0.0.1:8080/api/state");
        assert_eq!(
            e.telemetry_url(),
            "ws://127.0.0.1:8080/ws/telemetry?token=a%20b%26c"
        );
        assert_eq!(e.authorization().as_deref(), Some("Bearer a b&c"));
        let s = Endpoint::new("https://lab", "");
        assert_eq!(s.telemetry_url(), "wss://lab/ws/telemetry");
        assert_eq!(s.authorization(), None);
    }
}
