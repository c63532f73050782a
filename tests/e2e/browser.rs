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
use crate::support::Scratch;
use crate::support::external::{required, screenshot_dir};
use crate::support::http::request;
use crate::support::served::Served;

const W: u32 = 1280;
const H: u32 = 800;

fn probe(browser: &mut Browser) -> Option<Value> {
    let js = "document.getElementById('tandem_canvas').dataset.probe || null";
    let text = browser.eval(js);
    serde_json::from_str(text.as_str()?).ok()
}

fn wait_for(what: &str, within: Duration, mut ok: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ok() {
        assert!(start.elapsed() < within, "{what}: not within {within:?}");
        std::thread::sleep(Duration::from_millis(200));
    }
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
    let exe = find_chromium();
    if !required("chromium (headless browser test)", exe.is_some()) {
        return;
    }
    let exe = exe.expect("checked");
    let served = Served::start();
    // Something to watch: the scripted person walks the object.
    served.start_scenario(r#"{"scenario":"arc","move_time_s":20.0}"#);
    let profile = Scratch::new("chromium-profile");
    let mut browser = Browser::launch(&exe, &served.page_url(), &profile.path(""), W, H);

    // The app is up when it has published where the BAP box is and
    // telemetry has arrived.
    wait_for(
        "the dashboard to start and receive telemetry",
        Duration::from_secs(90),
        || {
            probe(&mut browser).is_some_and(|p| {
                p["rects"]["bap"].is_array()
                    && p["values"]["ticks"]
                        .as_str()
                        .and_then(|t| t.parse::<u64>().ok())
                        .is_some_and(|t| t > 100)
            })
        },
    );
    let shots = screenshot_dir();
    let first = browser.screenshot_png();
    std::fs::write(shots.join("browser-1.png"), &first).expect("save");
    std::thread::sleep(Duration::from_millis(1500));
    let second = browser.screenshot_png();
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
    browser.click(r[0] + r[2] / 2.0, r[1] + r[3] / 2.0);
    let start = Instant::now();
    while served.api_blocking("GET", "/api/state", None).1["bap"] == bap_before {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "GET /api/state still shows bap = {bap_before} 20 s after the click at {r:?}; the page: {:?}",
            probe(&mut browser)
        );
        std::thread::sleep(Duration::from_millis(200));
    }
    let expected = (!bap_before.as_bool().expect("bool")).to_string();
    wait_for(
        "the page to show the new value",
        Duration::from_secs(10),
        || probe(&mut browser).is_some_and(|p| p["values"]["bap"] == expected.as_str()),
    );

    // The server restarts on the same address: the page notices, says so,
    // and reconnects on its own.
    let addr = served.addr.clone();
    drop(served);
    let link =
        |b: &mut Browser| probe(b).and_then(|p| p["values"]["link"].as_str().map(str::to_owned));
    wait_for(
        "the page to report the lost server",
        Duration::from_secs(15),
        || {
            link(&mut browser)
                .is_some_and(|l| l.starts_with("disconnected") || l.starts_with("reconnecting"))
        },
    );
    let _again = Served::start_on(&addr);
    wait_for(
        "the page to reconnect on its own",
        Duration::from_secs(30),
        || link(&mut browser).is_some_and(|l| l == "connected"),
    );
}
