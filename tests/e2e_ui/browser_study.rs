//! The dashboard as a study runs it, in headless Chromium: a
//! trial recorded before a server restart opens directly from
//! `/?token=T&trial=NAME` and is drawn; a page without its token says how
//! to get one; a killed server turns the banner to DISCONNECTED with every
//! control but E-STOP off.
//!
//! Needs Debian's `chromium`: skipped loudly without it, except in CI
//! (`CI=true`), where it fails.

use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::cdp::{Browser, decode_png, distinct_colours, find_chromium};
use crate::external::{required, screenshot_dir};
use crate::support::Scratch;
use crate::support::served::{Served, TOKEN};

const W: u32 = 1280;
const H: u32 = 720;

fn probe(browser: &mut Browser) -> Option<Value> {
    browser.probe().ok().flatten()
}

/// The page's probe value `name`, or "".
fn value(p: &Value, name: &str) -> String {
    p["values"][name].as_str().unwrap_or_default().to_owned()
}

/// Polls the probe until `ok` holds; the failure shows the last values.
fn wait_for(browser: &mut Browser, what: &str, within: Duration, ok: impl Fn(&Value) -> bool) {
    let start = Instant::now();
    loop {
        let p = probe(browser);
        if p.as_ref().is_some_and(&ok) {
            return;
        }
        assert!(
            start.elapsed() < within,
            "{what}: not within {within:?}; the page shows {:?}",
            p.map(|p| p["values"].clone())
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Records one short trial (an arc, started and stopped through REST) in
/// `dir` and returns its name once its trial file says complete.
fn record_a_trial(served: &Served, dir: &Path) -> String {
    let body = r#"{"scenario":"arc","start_delay_s":0.0,"move_time_s":2.0}"#;
    assert_eq!(
        served
            .api_blocking("POST", "/api/sim/scenario", Some(body))
            .0,
        200
    );
    assert_eq!(
        served.api_blocking("POST", "/api/control/start", None).0,
        200
    );
    std::thread::sleep(Duration::from_millis(1500));
    assert_eq!(
        served.api_blocking("POST", "/api/control/stop", None).0,
        200
    );
    let start = Instant::now();
    loop {
        let done = std::fs::read_dir(dir).ok().and_then(|entries| {
            entries.filter_map(Result::ok).find_map(|e| {
                let file = e.file_name().to_string_lossy().into_owned();
                let name = file.strip_suffix(".trial.json")?.to_owned();
                let v: Value =
                    serde_json::from_str(&std::fs::read_to_string(e.path()).ok()?).ok()?;
                (v["complete"] == true).then_some(name)
            })
        });
        if let Some(name) = done {
            return name;
        }
        assert!(
            start.elapsed() < Duration::from_secs(15),
            "no complete trial in {}",
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[test]
fn a_trial_opens_from_its_url_after_a_restart_and_a_dead_server_disables_the_controls() {
    let _turn = crate::one_at_a_time();
    let exe = find_chromium();
    if !required("chromium (headless browser test)", exe.is_some()) {
        return;
    }
    let exe = exe.expect("checked");
    let scratch = Scratch::new("browser-study");
    let dir = scratch.path("rec");
    let rec = dir.to_str().expect("utf8");
    let name = {
        let served = Served::start_args(&["--recordings", rec]);
        record_a_trial(&served, &dir)
    }; // the first server is gone here
    let served = Served::start_args(&["--recordings", rec]);
    let url = format!("http://{}/?token={TOKEN}&trial={name}", served.addr);
    let profile = Scratch::new("chromium-profile-study");
    let mut browser = Browser::launch(&exe, &url, &profile.path(""), W, H).expect("chromium");
    // The trial file says how many ticks the trial has; the plots must
    // draw all of them over the whole trial.
    let trial: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("{name}.trial.json"))).expect("trial file"),
    )
    .expect("json");
    let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).expect("csv");
    let ticks = csv.lines().count() - 1;
    // The first column is the tick's time (s).
    let time_of = |line: Option<&str>| -> f64 {
        let cell = line.and_then(|l| l.split(',').next()).expect("a row");
        cell.parse().expect("time")
    };
    let (t0, t1) = (time_of(csv.lines().nth(1)), time_of(csv.lines().last()));
    assert!(ticks > 500, "{ticks} ticks recorded; {trial}");
    wait_for(
        &mut browser,
        "the trial to open in review, every tick drawn",
        Duration::from_secs(120),
        |p| {
            value(p, "view") == "review"
                && value(p, "trial") == name
                && value(p, "plot_samples") == ticks.to_string()
        },
    );
    let window = value(&probe(&mut browser).expect("probe"), "plot_window");
    let (a, b) = window.split_once("..").expect("a..b");
    let (a, b): (f64, f64) = (a.parse().expect("a"), b.parse().expect("b"));
    assert!(
        a <= t0 + 0.01 && b >= t1 - 0.01,
        "window {window} against the trial's {t0}..{t1} s"
    );
    // Drawn: the plots carry the trial (many colours), and the live side
    // is up meanwhile (the banner reads the restarted server).
    wait_for(
        &mut browser,
        "the live banner",
        Duration::from_secs(60),
        |p| value(p, "banner") == "IDLE",
    );
    let shot = browser.screenshot_png().expect("screenshot");
    std::fs::write(screenshot_dir().join("browser-review.png"), &shot).expect("save");
    let (rgba, w, h) = decode_png(&shot);
    assert_eq!((w, h), (W, H));
    let colours = distinct_colours(&rgba);
    assert!(colours > 200, "the review looks blank: {colours} colours");

    // The server dies: the banner says so and only E-STOP stays on.
    drop(served);
    wait_for(
        &mut browser,
        "DISCONNECTED with the controls off",
        Duration::from_secs(30),
        |p| {
            value(p, "banner") == "DISCONNECTED"
                && value(p, "live") == "false"
                && ["start_enabled", "stop_enabled", "reset_enabled"]
                    .iter()
                    .all(|k| value(p, k) == "false")
        },
    );
}

#[test]
fn a_page_without_its_token_says_how_to_get_one() {
    let _turn = crate::one_at_a_time();
    let exe = find_chromium();
    if !required("chromium (headless browser test)", exe.is_some()) {
        return;
    }
    let exe = exe.expect("checked");
    let served = Served::start();
    let profile = Scratch::new("chromium-profile-token");
    let url = format!("http://{}/", served.addr);
    let mut browser = Browser::launch(&exe, &url, &profile.path(""), W, H).expect("chromium");
    wait_for(
        &mut browser,
        "the NO TOKEN banner",
        Duration::from_secs(120),
        |p| value(p, "banner") == "NO TOKEN",
    );
}
