//! The handshake's rules: the subprotocol and, on a control port, the
//! origin.

use axum::http::HeaderValue;

use super::*;

fn headers(pairs: &[(&'static str, &str)]) -> HeaderMap {
    let mut h = HeaderMap::new();
    for (k, v) in pairs {
        h.append(*k, HeaderValue::from_str(v).expect("header"));
    }
    h
}

#[test]
fn either_subprotocol_is_taken_and_nothing_else() {
    let offer = |p: &str| negotiate(&headers(&[("sec-websocket-protocol", p)]));
    assert_eq!(
        offer("foxglove.websocket.v1"),
        Some("foxglove.websocket.v1")
    );
    assert_eq!(offer("foxglove.sdk.v1"), Some("foxglove.sdk.v1"));
    assert_eq!(
        offer("x, foxglove.websocket.v1, foxglove.sdk.v1"),
        Some("foxglove.websocket.v1")
    );
    assert_eq!(offer("foxglove.websocket.v2"), None);
    assert_eq!(negotiate(&HeaderMap::new()), None);
}

#[test]
fn a_control_port_refuses_foreign_web_pages() {
    let allowed = vec![normalize_origin("http://lab.example:9000").expect("origin")];
    let may = |origin: Option<&str>| {
        let h = origin.map_or_else(HeaderMap::new, |o| headers(&[("origin", o)]));
        origin_may_control(&h, &allowed)
    };
    assert!(may(None), "a desktop app or script sends no Origin");
    assert!(may(Some("https://app.foxglove.dev")));
    assert!(!may(Some("file://")), "a local file's page");
    assert!(!may(Some("file:///home/lab/x.html")));
    assert!(!may(Some("null")), "any page's sandboxed iframe");
    assert!(may(Some("http://lab.example:9000")));
    assert!(!may(Some("https://evil.example")));
    assert!(
        !may(Some("http://127.0.0.1:8080")),
        "not even this server's dashboard page"
    );
    assert!(!may(Some("garbage")));
    let files = vec![crate::origin::normalize_allowed_origin("file://").expect("file")];
    let h = |o: &str| headers(&[("origin", o)]);
    assert!(origin_may_control(&h("file://"), &files), "listed: trusted");
    assert!(!origin_may_control(&h("null"), &files), "null never");
}
