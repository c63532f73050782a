//! Regression tests (the browser-facing half of the HTTP surface and
//! the REST fuzz): a cross-site `text/plain` POST or a foreign `Origin`
//! cannot drive the robot, every error is the JSON error body, and no
//! REST body — garbage, truncated, mistyped, `null`, huge — crashes the
//! server or leaves a non-finite parameter in force.

use serde_json::{Value, json};

use crate::support::http::request;
use crate::support::served::{Served, TOKEN};

fn state(served: &Served) -> Value {
    let (status, body) = served.api_blocking("GET", "/api/state", None);
    assert_eq!(status, 200, "{body}");
    body
}

#[test]
fn a_cross_site_text_plain_post_with_the_token_in_the_url_is_refused() {
    let served = Served::start();
    let path = format!("/api/control/start?token={TOKEN}");
    let r = request(
        &served.addr,
        "POST",
        &path,
        None,
        Some("{}"),
        &[("Content-Type", "text/plain;charset=UTF-8")],
    );
    assert_eq!(r.status, 415, "{}", r.text());
    assert_eq!(r.json()["field"], "Content-Type", "{}", r.text());
    let r = request(
        &served.addr,
        "POST",
        &path,
        None,
        Some("a=1"),
        &[("Content-Type", "application/x-www-form-urlencoded")],
    );
    assert_eq!(r.status, 415, "{}", r.text());
    assert_eq!(state(&served)["control"], "idle", "nothing started");
}

#[test]
fn a_request_from_a_foreign_origin_changes_nothing() {
    let served = Served::start();
    let r = request(
        &served.addr,
        "POST",
        "/api/control/start",
        Some(TOKEN),
        Some("{}"),
        &[("Origin", "http://evil.example")],
    );
    assert_eq!(r.status, 403, "{}", r.text());
    assert!(r.json()["error"].is_string(), "{}", r.text());
    let r = request(
        &served.addr,
        "PATCH",
        "/api/params",
        Some(TOKEN),
        Some(r#"{"bap": false}"#),
        &[("Origin", "http://evil.example")],
    );
    assert_eq!(r.status, 403, "{}", r.text());
    assert_eq!(state(&served)["control"], "idle");
    assert_eq!(state(&served)["bap"], true);
    // The dashboard's own page (same origin) works.
    let own = format!("http://{}", served.addr);
    let r = request(
        &served.addr,
        "POST",
        "/api/control/start",
        Some(TOKEN),
        Some("{}"),
        &[("Origin", own.as_str())],
    );
    assert_eq!(r.status, 200, "{}", r.text());
    // And an e-stop is never refused, whatever its origin or body.
    let r = request(
        &served.addr,
        "POST",
        "/api/control/estop",
        Some(TOKEN),
        Some("not json"),
        &[
            ("Origin", "http://evil.example"),
            ("Content-Type", "text/plain"),
        ],
    );
    assert_eq!(r.status, 200, "{}", r.text());
    assert_eq!(state(&served)["control"], "estopped");
}

#[test]
fn every_error_is_the_json_error_body() {
    let served = Served::start();
    let huge = "x".repeat(3 << 20);
    let cases: [(&str, &str, Option<&str>, u16); 4] = [
        ("PATCH", "/api/params", Some(huge.as_str()), 413),
        ("DELETE", "/api/params", None, 405),
        // The WebSocket extractor's own rejection (no upgrade headers).
        ("GET", "/ws/telemetry", None, 0),
        ("GET", "/api/nothing-here", None, 404),
    ];
    for (method, path, body, want) in cases {
        let r = request(&served.addr, method, path, Some(TOKEN), body, &[]);
        if want == 0 {
            assert!(
                (400..500).contains(&r.status),
                "{method} {path}: {}",
                r.text()
            );
        } else {
            assert_eq!(r.status, want, "{method} {path}: {}", r.text());
        }
        assert!(
            r.header("content-type")
                .is_some_and(|c| c.starts_with("application/json")),
            "{method} {path}: {:?}",
            r.headers
        );
        assert!(
            r.json()["error"].is_string(),
            "{method} {path}: {}",
            r.text()
        );
    }
}

/// A deterministic generator (xorshift) so a failure can be replayed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[(self.next() % items.len() as u64) as usize]
    }
}

/// Bodies of every kind a careless or hostile client sends.
fn garbage(rng: &mut Rng, keys: &[&str]) -> String {
    let values = [
        "null",
        "NaN",
        "1e999",
        "-1e999",
        "1e-320",
        "\"1\"",
        "true",
        "[]",
        "{}",
        "-0",
        "0",
        "123456789012345678901234567890",
        "\"\u{202e}\"",
        "[[[[[[[[[[1]]]]]]]]]]",
    ];
    match rng.next() % 6 {
        0 => {
            let n = (rng.next() % 64) as usize;
            (0..n)
                .map(|_| (rng.next() % 94 + 32) as u8 as char)
                .collect()
        }
        1 => format!("{{\"{}\": {}", rng.pick(keys), rng.pick(&values)),
        2 => format!("{{\"{}\": {}}}", rng.pick(keys), rng.pick(&values)),
        3 => format!(
            "{{\"{}\": {}, \"{}\": {}}}",
            rng.pick(keys),
            rng.pick(&values),
            rng.pick(keys),
            rng.pick(&values)
        ),
        4 => format!("{}{}", "[".repeat(200), "]".repeat(200)),
        _ => rng.pick(&values).to_string(),
    }
}

#[test]
fn no_rest_body_crashes_the_server_or_moves_the_robot() {
    let served = Served::start();
    let routes: [(&str, &str, &[&str]); 8] = [
        (
            "PATCH",
            "/api/params",
            &["v_max_xy", "f0", "bap", "damping_mode", "zeta_low"],
        ),
        ("POST", "/api/control/start", &["x"]),
        ("POST", "/api/control/stop", &["x"]),
        ("POST", "/api/control/reset", &["estop"]),
        ("POST", "/api/sim/hand", &["fx", "fy", "tau"]),
        (
            "POST",
            "/api/sim/scenario",
            &["scenario", "distance_m", "sensor_hz"],
        ),
        ("POST", "/api/calibration/record", &["seconds", "path"]),
        ("POST", "/api/experiments", &["runs", "duration_s"]),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut answered = 0;
    for (method, path, keys) in routes {
        for _ in 0..40 {
            let body = garbage(&mut rng, keys);
            let r = request(&served.addr, method, path, Some(TOKEN), Some(&body), &[]);
            assert!(
                r.status < 500 || r.status == 503,
                "{method} {path} {body:?}: {} {}",
                r.status,
                r.text()
            );
            assert!(
                r.json()["error"].is_string() || r.status < 400,
                "{method} {path} {body:?}: {}",
                r.text()
            );
            answered += 1;
        }
    }
    assert_eq!(answered, 8 * 40);
    // Whatever was accepted, the parameters in force stayed numbers.
    let (_, params) = served.api_blocking("GET", "/api/params", None);
    for (name, value) in params.as_object().expect("params") {
        assert!(
            value.is_boolean() || value.is_string() || value.as_f64().is_some_and(f64::is_finite),
            "{name}: {value}"
        );
    }
    let (status, health) = served.api_blocking("GET", "/api/health", None);
    assert_eq!((status, &health["status"]), (200, &json!("ok")));
}
