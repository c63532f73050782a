//! The dashboard in a real browser: headless Chromium opens the page a
//! running `tandem serve` serves, the wasm app renders into its canvas
//! (WebGL2 on SwiftShader: headless Chromium has no WebGPU adapter), the
//! picture changes as telemetry flows, and a click on the BAP box changes
//! `GET /api/state`. egui draws everything into one canvas, so the test
//! finds the box through the rectangles the app publishes on the canvas
//! (`data-probe`). Then the server restarts on the same address and the
//! page must say so and reconnect by itself.
//!
//! Needs Debian's `chromium`: skipped loudly without it, except in CI
//! (`CI=true`), where it fails.

use std::time::{Duration, Instant};

use serde_json::Value;

use crate::cdp::{Browser, changed_fraction, decode_png, distinct_colours, find_chromium};
use crate::external::{required, screenshot_dir};
use crate::support::Scratch;
use crate::support::http::request;
use crate::support::served::Served;

const W: u32 = 1280;
const H: u32 = 800;

fn probe(browser: &mut Browser) -> Option<Value> {
    browser.probe().expect("read the probe")
}

/// Polls the page's probe until `ok` holds for it. The failure names every
/// link status the page showed meanwhile, and its last values.
fn wait_for(browser: &mut Browser, what: &str, within: Duration, ok: impl Fn(&Value) -> bool) {
    let start = Instant::now();
    let mut links: Vec<String> = Vec::new();
    loop {
        let p = probe(browser);
        if let Some(p) = &p {
            if ok(p) {
                return;
            }
            if let Some(l) = p["values"]["link"].as_str()
                && links.last().map(String::as_str) != Some(l)
            {
                links.push(l.to_owned());
            }
        }
        assert!(
            start.elapsed() < within,
            "{what}: not within {within:?}; the page showed links {links:?}; now {:?}",
            p.map(|p| p["values"].clone())
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// The page's link status, if it published one.
fn link(p: &Value) -> &str {
    p["values"]["link"].as_str().unwrap_or_default()
}

fn frame(browser: &mut Browser) -> Option<u64> {
    probe(browser)?["values"]["frame"].as_str()?.parse().ok()
}

/// Frames the page draws per second, over one second.
fn frame_rate(browser: &mut Browser) -> f64 {
    let (f0, t0) = (frame(browser).unwrap_or(0), Instant::now());
    std::thread::sleep(Duration::from_secs(1));
    let f1 = frame(browser).unwrap_or(0);
    f1.saturating_sub(f0) as f64 / t0.elapsed().as_secs_f64()
}

/// Clicks at `at` until `GET /api/state` shows `bap` other than `before`;
/// returns the page's frame rate and the clicks it took.
fn click_until_server_changes(
    browser: &mut Browser,
    served: &Served,
    at: (f64, f64),
    before: &Value,
) -> (f64, u32) {
    const CLICKS: u32 = 3;
    let fps = frame_rate(browser);
    for clicks in 1..=CLICKS {
        browser.click(at.0, at.1).expect("click");
        let start = Instant::now();
        loop {
            if served.api_blocking("GET", "/api/state", None).1["bap"] != *before {
                return (fps, clicks);
            }
            let p = probe(browser);
            let pending = p
                .as_ref()
                .and_then(|p| p["values"]["bap_pending"].as_str())
                .is_some_and(|s| !s.is_empty());
            let shown = p.as_ref().map(|p| p["values"]["bap"].clone());
            let lost = !pending && shown == Some(Value::from(before.to_string()));
            if lost && start.elapsed() > Duration::from_secs(5) {
                break;
            }
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "GET /api/state still shows bap = {before} 20 s after click {clicks} at {at:?} \
                 ({fps:.1} frames/s); the page: {p:?}"
            );
            std::thread::sleep(Duration::from_millis(200));
        }
    }
    panic!(
        "{CLICKS} clicks at {at:?} never reached the server ({fps:.1} frames/s): bap = {before}; \
         the page: {:?}",
        probe(browser)
    );
}

#[test]
fn the_page_is_served_with_its_bundle() {
    let served = Served::start();
    let page = request(&served.addr, "GET", "/", None, None, &[]);
    assert_eq!(page.status, 200, "the page needs no token");
    let html = page.text();
    assert!(html.contains("tandem_canvas"), "{html}");
    assert!(
        page.header("content-type")
            .unwrap_or("")
            .starts_with("text/html")
    );
    let wasm = request(
        &served.addr,
        "GET",
        "/tandem_ui_bg.wasm",
        None,
        None,
        &[("Accept-Encoding", "gzip, deflate")],
    );
    assert_eq!(wasm.status, 200);
    assert_eq!(wasm.header("content-type"), Some("application/wasm"));
    assert_eq!(wasm.header("content-encoding"), Some("gzip"));
    assert_eq!(&wasm.body[..2], [0x1f, 0x8b], "gzip magic");
    let api = request(&served.addr, "GET", "/api/state", None, None, &[]);
    assert_eq!(api.status, 401, "the API still needs the token");
}

#[test]
fn chromium_renders_the_dashboard_and_a_click_toggles_bap() {
    let _turn = crate::one_at_a_time();
    let exe = find_chromium();
    if !required("chromium (headless browser test)", exe.is_some()) {
        return;
    }
    let exe = exe.expect("checked");
    let served = Served::start();
    // Something to watch: the scripted person walks the object.
    served.start_scenario(r#"{"scenario":"arc","move_time_s":20.0}"#);
    let profile = Scratch::new("chromium-profile");
    let mut browser = Browser::launch(&exe, &served.page_url(), &profile.path(""), W, H)
        .expect("launch chromium");

    // The app is up when it has published where the BAP box is and
    // telemetry has arrived.
    wait_for(
        &mut browser,
        "the dashboard to start and receive telemetry",
        Duration::from_secs(90),
        |p| {
            p["rects"]["bap"].is_array()
                && p["values"]["ticks"]
                    .as_str()
                    .and_then(|t| t.parse::<u64>().ok())
                    .is_some_and(|t| t > 100)
        },
    );
    let shots = screenshot_dir();
    let first = browser.screenshot_png().expect("screenshot");
    std::fs::write(shots.join("browser-1.png"), &first).expect("save");
    std::thread::sleep(Duration::from_millis(1500));
    let second = browser.screenshot_png().expect("screenshot");
    std::fs::write(shots.join("browser-2.png"), &second).expect("save");
    let (a, w, h) = decode_png(&first);
    let (b, ..) = decode_png(&second);
    assert_eq!((w, h), (W, H));
    let colours = distinct_colours(&a);
    assert!(colours > 200, "the canvas looks blank: {colours} colours");
    let changed = changed_fraction(&a, &b);
    assert!(changed > 0.005, "the plots did not move: {changed}");
    eprintln!(
        "browser screenshots in {} ({colours} colours, {:.1}% changed)",
        shots.display(),
        changed * 100.0
    );

    let bap_before = served.api_blocking("GET", "/api/state", None).1["bap"].clone();
    assert!(bap_before.is_boolean(), "{bap_before}");
    let p = probe(&mut browser).expect("probe");
    let r: Vec<f64> = p["rects"]["bap"]
        .as_array()
        .expect("bap rect")
        .iter()
        .filter_map(Value::as_f64)
        .collect();
    let (x, y) = (r[0] + r[2] / 2.0, r[1] + r[3] / 2.0);
    // A click the page never saw (frames starved by a busy machine) is
    // tried again, but only when the page shows the old value and has no
    // request in flight, so a slow answer is never toggled back.
    let (fps, clicks) = click_until_server_changes(&mut browser, &served, (x, y), &bap_before);
    eprintln!("the BAP box toggled after {clicks} click(s); the page drew {fps:.1} frames/s");
    let expected = (!bap_before.as_bool().expect("bool")).to_string();
    wait_for(
        &mut browser,
        "the page to show the new value",
        Duration::from_secs(10),
        |p| p["values"]["bap"] == expected.as_str(),
    );

    // The server restarts on the same address: the page notices, says so,
    // and reconnects on its own.
    let addr = served.addr.clone();
    drop(served);
    wait_for(
        &mut browser,
        "the page to report the lost server",
        Duration::from_secs(15),
        |p| link(p).starts_with("disconnected") || link(p).starts_with("reconnecting"),
    );
    let _again = Served::start_on(&addr);
    wait_for(
        &mut browser,
        "the page to reconnect on its own",
        Duration::from_secs(30),
        |p| link(p) == "connected",
    );
}
