//! The `Origin` check that every door applies: to WebSocket upgrades (the
//! telemetry and drive sockets, the Foxglove port) and to requests that
//! change something (the REST guard). Browsers send no CORS preflight for a WebSocket, so
//! without this check any page the operator has open could open a socket
//! with a token it got hold of (a `?token=` URL in history, a shared link).
//! Allowed: no `Origin` at all (the native console, scripts: not a
//! browser), the same origin (the dashboard this server serves: `Origin`'s
//! host and port are the request's `Host`), or an origin listed in
//! `[server] allowed_origins`. Everything else is refused with 403:
//! `null` always (every sandboxed iframe of any page sends it, so it names
//! no one), and `file://` unless the list names it ([`FILE_ORIGIN`]).

use axum::http::HeaderMap;
use axum::http::header::{HOST, ORIGIN};

/// `scheme://host[:port]` in lower case, without the scheme's default port
/// (what a browser sends, and what `allowed_origins` entries become); None
/// for anything else (a path, user info, `null`, another scheme).
#[must_use]
pub fn normalize_origin(text: &str) -> Option<String> {
    let text = text.trim().to_ascii_lowercase();
    let (scheme, authority) = text.split_once("://")?;
    let default_port = match scheme {
        "http" => "80",
        "https" => "443",
        _ => return None,
    };
    let authority = authority.strip_suffix('/').unwrap_or(authority);
    let valid = !authority.is_empty()
        && authority
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-.:[]".contains(&b));
    if !valid {
        return None;
    }
    let authority = strip_port(authority, default_port);
    Some(format!("{scheme}://{authority}"))
}

/// The `[server] allowed_origins` entry that trusts pages loaded from
/// files, and desktop apps whose pages are files (an Electron app such as
/// a desktop Foxglove or Lichtblick that sends `Origin: file://`). It
/// trusts every local HTML file a browser opens too, so it is never a
/// default.
pub const FILE_ORIGIN: &str = "file://";

/// An `allowed_origins` entry as it is kept: [`normalize_origin`], or
/// [`FILE_ORIGIN`] for `file://` (any case, with or without a path's `/`).
#[must_use]
pub fn normalize_allowed_origin(text: &str) -> Option<String> {
    let lower = text.trim().to_ascii_lowercase();
    if lower.trim_end_matches('/') == "file:" {
        return Some(FILE_ORIGIN.to_owned());
    }
    normalize_origin(text)
}

/// Whether a browser's `Origin` value is one `allowed` lists: a file page
/// only where [`FILE_ORIGIN`] is listed, `null` never.
#[must_use]
pub fn origin_listed(origin: &str, allowed: &[String]) -> bool {
    if origin.trim().to_ascii_lowercase().starts_with(FILE_ORIGIN) {
        return allowed.iter().any(|a| a == FILE_ORIGIN);
    }
    normalize_origin(origin).is_some_and(|o| allowed.contains(&o))
}

/// `authority` without `:port` when that is `default_port`.
fn strip_port<'a>(authority: &'a str, default_port: &str) -> &'a str {
    match authority.rsplit_once(':') {
        // Not the colon of a bare IPv6 literal ("[::1]" has none after ']').
        Some((host, port)) if port == default_port && !host.ends_with(':') => host,
        _ => authority,
    }
}

/// Whether an upgrade with these headers may proceed.
#[must_use]
pub fn origin_allowed(headers: &HeaderMap, allowed: &[String]) -> bool {
    let Some(origin) = headers.get(ORIGIN) else {
        return true;
    };
    let Ok(text) = origin.to_str() else {
        return false;
    };
    if origin_listed(text, allowed) {
        return true;
    }
    let Some(origin) = normalize_origin(text) else {
        return false;
    };
    let host = headers.get(HOST).and_then(|h| h.to_str().ok());
    let same = host.and_then(|host| {
        let scheme = origin.split_once("://")?.0;
        normalize_origin(&format!("{scheme}://{host}"))
    });
    same.is_some_and(|same| same == origin)
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn headers(origin: Option<&str>, host: Option<&str>) -> HeaderMap {
        let mut h = HeaderMap::new();
        if let Some(o) = origin {
            h.insert(ORIGIN, HeaderValue::from_str(o).expect("ascii"));
        }
        if let Some(o) = host {
            h.insert(HOST, HeaderValue::from_str(o).expect("ascii"));
        }
        h
    }

    #[test]
    fn origins_normalise_like_a_browser_sends_them() {
        let n = normalize_origin;
        assert_eq!(
            n("http://Lab-PC:8080").as_deref(),
            Some("http://lab-pc:8080")
        );
        assert_eq!(n("http://lab:80").as_deref(), Some("http://lab"));
        assert_eq!(n("https://lab:443/").as_deref(), Some("https://lab"));
        assert_eq!(n("https://lab:80").as_deref(), Some("https://lab:80"));
        assert_eq!(n("http://[::1]:8080").as_deref(), Some("http://[::1]:8080"));
        assert_eq!(n("http://[::1]").as_deref(), Some("http://[::1]"));
        for bad in [
            "null",
            "",
            "lab:8080",
            "ftp://lab",
            "http://",
            "http://lab/path",
            "http://user@lab",
            "http://lab?x",
        ] {
            assert_eq!(n(bad), None, "{bad}");
        }
    }

    #[test]
    fn no_origin_same_origin_and_listed_origins_pass() {
        let listed = vec!["http://dash.lab:9000".to_owned()];
        assert!(origin_allowed(&headers(None, Some("127.0.0.1:8080")), &[]));
        assert!(origin_allowed(&headers(None, None), &[]));
        assert!(origin_allowed(
            &headers(Some("http://127.0.0.1:8080"), Some("127.0.0.1:8080")),
            &[]
        ));
        assert!(origin_allowed(
            &headers(Some("http://LAB"), Some("lab:80")),
            &[]
        ));
        assert!(origin_allowed(
            &headers(Some("http://dash.lab:9000"), Some("127.0.0.1:8080")),
            &listed
        ));
    }

    #[test]
    fn foreign_origins_are_refused() {
        let listed = vec!["http://dash.lab:9000".to_owned()];
        for (origin, host) in [
            ("http://evil.example", Some("127.0.0.1:8080")),
            ("http://127.0.0.1:8081", Some("127.0.0.1:8080")),
            ("http://127.0.0.1:8080", None),
            ("null", Some("127.0.0.1:8080")),
            ("https://dash.lab:9000", Some("127.0.0.1:8080")),
            ("http://127.0.0.1:8080.evil.example", Some("127.0.0.1:8080")),
            ("file://", Some("127.0.0.1:8080")),
            ("file:///home/lab/page.html", Some("127.0.0.1:8080")),
        ] {
            assert!(
                !origin_allowed(&headers(Some(origin), host), &listed),
                "{origin} {host:?}"
            );
        }
    }

    #[test]
    fn file_pages_pass_only_where_listed_and_null_never() {
        let files = vec![FILE_ORIGIN.to_owned()];
        let host = Some("127.0.0.1:8080");
        assert!(origin_allowed(&headers(Some("file://"), host), &files));
        assert!(origin_allowed(
            &headers(Some("FILE:///x.html"), host),
            &files
        ));
        assert!(!origin_allowed(&headers(Some("null"), host), &files));
        assert!(!origin_allowed(
            &headers(Some("http://evil.example"), host),
            &files
        ));
        for entry in ["file://", "FILE:///", "file:"] {
            assert_eq!(
                normalize_allowed_origin(entry).as_deref(),
                Some(FILE_ORIGIN)
            );
        }
        assert_eq!(normalize_allowed_origin("null"), None);
        assert_eq!(
            normalize_allowed_origin("HTTP://Lab:80").as_deref(),
            Some("http://lab")
        );
    }
}
