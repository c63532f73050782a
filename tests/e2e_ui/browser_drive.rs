//! Manual drive from the page in headless Chromium, keys in
//! as a user's: Shift+W through the DevTools protocol drives the
//! simulated robot (the drive is recorded as a trial of kind `manual`
//! whose log has the robot going forward), and releasing Shift ends the
//! drive (the server back to idle).
//!
//! Needs Debian's `chromium`: skipped loudly without it, except in CI
//! (`CI=true`), where it fails.

use std::path::Path;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::cdp::{Browser, find_chromium};
use crate::external::required;
use crate::support::Scratch;
use crate::support::served::Served;

fn key(browser: &mut Browser, kind: &str, key: &str, shift: bool) {
    let (code, vk) = if key == "Shift" {
        ("ShiftLeft", 16)
    } else {
        ("KeyW", 87)
    };
    browser
        .call(
            "Input.dispatchKeyEvent",
            json!({"type": kind, "key": key, "code": code, "windowsVirtualKeyCode": vk,
                   "modifiers": if shift { 8 } else { 0 }}),
        )
        .expect("key event");
}

fn until(what: &str, within: Duration, mut ok: impl FnMut() -> bool) {
    let start = Instant::now();
    while !ok() {
        assert!(start.elapsed() < within, "{what}: not within {within:?}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The page's drive session and link (its probe), for a failure's message.
fn drive_probe(browser: &mut Browser) -> String {
    let p = browser.probe().ok().flatten().unwrap_or_default();
    let v = &p["values"];
    format!(
        "{}; link {}; banner {}",
        v["drive"].as_str().unwrap_or("?"),
        v["drive_link"].as_str().unwrap_or("?"),
        v["banner"].as_str().unwrap_or("?")
    )
}

/// The newest complete manual trial in `dir`: its name.
fn manual_trial(dir: &Path) -> Option<String> {
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(Result::ok)
        .find_map(|e| {
            let file = e.file_name().to_string_lossy().into_owned();
            let name = file.strip_suffix(".trial.json")?.to_owned();
            let v: Value = serde_json::from_str(&std::fs::read_to_string(e.path()).ok()?).ok()?;
            (v["complete"] == true && v["kind"] == "manual").then_some(name)
        })
}

#[test]
fn shift_w_in_the_page_drives_the_robot_and_releasing_shift_ends_the_drive() {
    let _turn = crate::one_at_a_time();
    let exe = find_chromium();
    if !required("chromium (headless browser test)", exe.is_some()) {
        return;
    }
    let exe = exe.expect("checked");
    let scratch = Scratch::new("browser-drive");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf8")]);
    let profile = Scratch::new("chromium-profile-drive");
    let mut browser =
        Browser::launch(&exe, &served.page_url(), &profile.path(""), 1280, 720).expect("chromium");
    until("the IDLE banner", Duration::from_secs(120), || {
        browser
            .probe()
            .ok()
            .flatten()
            .is_some_and(|p| p["values"]["banner"] == "IDLE")
    });
    browser
        .call(
            "Emulation.setFocusEmulationEnabled",
            json!({"enabled": true}),
        )
        .expect("focus");
    browser.click(640.0, 400.0).expect("click");
    // A press the console gave up on (its panel says "release and press
    // again": on a starved machine the page's state can fall stale, or the
    // entry not show in time) is pressed again, as the operator would;
    // three presses at most, and each one's outcome is printed.
    let driving = |served: &Served| {
        let s = served.api_blocking("GET", "/api/state", None).1;
        s["control"] == "manual" && s["drive"]["accepted"].as_u64() > Some(25)
    };
    let mut presses = 0;
    loop {
        presses += 1;
        // As an operator would: press only while the banner says the
        // state is live and idle (a starved page can fall STALE).
        until(
            "the IDLE banner before a press",
            Duration::from_secs(60),
            || {
                browser
                    .probe()
                    .ok()
                    .flatten()
                    .is_some_and(|p| p["values"]["banner"] == "IDLE")
            },
        );
        key(&mut browser, "keyDown", "Shift", true);
        key(&mut browser, "keyDown", "W", true);
        let start = Instant::now();
        let mut seen = String::new();
        while !driving(&served) && start.elapsed() < Duration::from_secs(15) {
            seen = drive_probe(&mut browser);
            if seen.starts_with("Stopped") {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        if driving(&served) {
            eprintln!("driving after press {presses}");
            break;
        }
        eprintln!("press {presses} did not drive: {seen}");
        assert!(
            presses < 3,
            "manual drive with targets after 3 presses: {seen}"
        );
        key(&mut browser, "keyUp", "W", true);
        key(&mut browser, "keyUp", "Shift", false);
        std::thread::sleep(Duration::from_millis(500));
    }
    key(&mut browser, "keyUp", "W", true);
    key(&mut browser, "keyUp", "Shift", false);
    until("idle after the release", Duration::from_secs(10), || {
        served.api_blocking("GET", "/api/state", None).1["control"] == "idle"
    });
    let mut name = None;
    until("the manual trial on file", Duration::from_secs(15), || {
        name = manual_trial(&dir);
        name.is_some()
    });
    let name = name.expect("found");
    let csv = std::fs::read_to_string(dir.join(format!("{name}.csv"))).expect("the trial's log");
    let mut lines = csv.lines();
    let col = lines
        .next()
        .expect("header")
        .split(',')
        .position(|h| h == "v_x(m/s)")
        .expect("a v_x column");
    let vx: Vec<f64> = lines
        .map(|l| {
            l.split(',')
                .nth(col)
                .expect("a cell")
                .parse::<f64>()
                .expect("a number")
        })
        .collect();
    let top = vx.iter().copied().fold(0.0_f64, f64::max);
    assert!(
        top > 0.05 && top <= 0.3 + 1e-9,
        "forward at most the drive's 0.3 m/s: {top}"
    );
    assert!(vx.iter().all(|v| *v >= -1e-9), "never backwards");
    assert!(
        vx.last().is_some_and(|v| v.abs() < 1e-9),
        "ends at rest: {:?}",
        vx.last()
    );
}
