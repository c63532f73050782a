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
    /// `base` is like `http://127.0.0.1:8080`, or the dashboard URL that
    /// `tandem serve` prints (`http://127.0.0.1:8080/?token=T`): a path,
    /// query and fragment are dropped, and the query's `token` is taken
    /// when `token` is empty. Without a scheme, `http://` is meant.
    #[must_use]
    pub fn new(base: &str, token: &str) -> Self {
        let base = base.trim();
        let base = base.split_once('#').map_or(base, |(b, _)| b);
        let (base, query) = base.split_once('?').unwrap_or((base, ""));
        let with_scheme = if base.contains("://") {
            base.to_owned()
        } else {
            format!("http://{base}")
        };
        // Keep scheme://authority only: the API lives at the root.
        let authority_end = with_scheme
            .find("://")
            .and_then(|i| with_scheme[i + 3..].find('/').map(|j| i + 3 + j))
            .unwrap_or(with_scheme.len());
        let from_url = query
            .split('&')
            .find_map(|kv| kv.strip_prefix("token="))
            .map(percent_decode);
        let token = if token.is_empty() {
            from_url.unwrap_or_default()
        } else {
            token.to_owned()
        };
        Self {
            base: with_scheme[..authority_end].to_owned(),
            token,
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
        self.ws_url("/ws/telemetry")
    }

    /// The manual drive's WebSocket URL, token in the query.
    #[must_use]
    pub fn drive_url(&self) -> String {
        self.ws_url("/ws/drive")
    }

    /// `path` on the server as a WebSocket URL, token in the query.
    fn ws_url(&self, path: &str) -> String {
        let ws = if let Some(rest) = self.base.strip_prefix("https://") {
            format!("wss://{rest}")
        } else if let Some(rest) = self.base.strip_prefix("http://") {
            format!("ws://{rest}")
        } else {
            format!("ws://{}", self.base)
        };
        if self.token.is_empty() {
            format!("{ws}{path}")
        } else {
            format!("{ws}{path}?token={}", percent_encode(&self.token))
        }
    }
}

/// Decodes `%XX` escapes (and `+` as a space, as a query may have it); a
/// broken escape stays as it is.
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| char::from(b).to_digit(16);
        match bytes[i] {
            b'%' if i + 2 < bytes.len() => {
                if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                    out.push((h * 16 + l) as u8);
                    i += 3;
                    continue;
                }
                out.push(b'%');
            }
            b'+' => out.push(b' '),
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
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
        assert_eq!(
            e.drive_url(),
            "ws://127.0.0.1:8080/ws/drive?token=a%20b%26c"
        );
        let s = Endpoint::new("https://lab", "");
        assert_eq!(s.telemetry_url(), "wss://lab/ws/telemetry");
        assert_eq!(s.drive_url(), "wss://lab/ws/drive");
        assert_eq!(s.authorization(), None);
    }

    /// `tandem ui --server <the URL serve prints>` used to fail
    /// with "handshake failed: 200 OK" (the page's URL, query and all,
    /// became the WebSocket's base).
    #[test]
    fn the_url_serve_prints_is_accepted() {
        let e = Endpoint::new("http://127.0.0.1:8080/?token=s3cr%2Ft", "");
        assert_eq!(e.base(), "http://127.0.0.1:8080");
        assert_eq!(e.authorization().as_deref(), Some("Bearer s3cr/t"));
        assert_eq!(
            e.telemetry_url(),
            "ws://127.0.0.1:8080/ws/telemetry?token=s3cr%2Ft"
        );
        // An explicit token wins; other keys, paths and fragments go.
        let e = Endpoint::new("http://lab:8080/index.html?trial=a&token=x#top", "y");
        assert_eq!(e.base(), "http://lab:8080");
        assert_eq!(e.authorization().as_deref(), Some("Bearer y"));
        // No scheme: http.
        assert_eq!(Endpoint::new("lab:8080", "").base(), "http://lab:8080");
        // A broken escape stays as typed.
        let e = Endpoint::new("http://h/?token=a%2", "");
        assert_eq!(e.authorization().as_deref(), Some("Bearer a%2"));
    }
}
