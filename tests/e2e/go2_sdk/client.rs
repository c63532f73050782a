//! Unitree's own `SportClient` driving `tandem fake-go2`: the stand-in
//! answers the SDK's calls as the service does, takes its Moves (50 Hz,
//! none lost), publishes state at its rate, tracks with its lag, and
//! drops to zero once the Moves stop (`tests/dds/sdk_sport_client.py`).

use std::process::Command;

use serde_json::Value;

use super::{script, sdk2_python};
use crate::hardware::rig::f;
use crate::support::child::{Killed, first_line};
use crate::support::{Scratch, netns, tandem};

#[test]
fn the_sdks_sport_client_drives_fake_go2() {
    if !netns::inside("go2_sdk::client::the_sdks_sport_client_drives_fake_go2") {
        return;
    }
    let Some(python) = sdk2_python() else { return };
    let scratch = Scratch::new("go2-client");
    let record = scratch.path("requests.csv");
    let mut standin = Killed(
        tandem()
            .arg("fake-go2")
            .arg("--record")
            .arg(&record)
            .stdout(std::process::Stdio::piped())
            .spawn()
            .expect("fake-go2"),
    );
    let ready = first_line(&mut standin.0);
    assert!(ready.contains("fake-go2 serving sport"), "{ready}");
    let out = Command::new(python)
        .current_dir(script(""))
        .arg(script("sdk_sport_client.py"))
        .output()
        .expect("run the SDK client");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).expect("JSON");
    eprintln!("SportClient vs fake-go2: {r}");
    assert_eq!(r["version"], serde_json::json!([0, "1.0.0.1"]), "{r}");
    assert_eq!(
        (r["balance_stand"].as_i64(), r["stop_move"].as_i64()),
        (Some(0), Some(0)),
        "{r}"
    );
    // 500 Hz published; a loaded machine delays the Python reader, not the rate.
    assert!(f(&r["state_hz"]) > 300.0, "state at its 500 Hz: {r}");
    let walking = &r["walking"];
    assert!(
        (f(&walking["vx"]) - 0.3).abs() < 0.01,
        "tracks Move after 1 s: {r}"
    );
    assert!((f(&walking["wz"]) - 0.2).abs() < 0.01, "{r}");
    assert_eq!(walking["mode"], 3, "locomotion: {r}");
    assert!(f(&walking["x"]) > 0.15, "it walked: {r}");
    let silent = &r["after_silence"];
    assert!(
        f(&silent["vx"]).abs() < 0.01,
        "no Move for 1 s: stopped: {r}"
    );
    assert_eq!(r["stop_move_again"], 0, "{r}");
    assert_eq!(r["front_flip"], 3203, "an api it does not serve: {r}");
    drop(standin);
    let text = std::fs::read_to_string(&record).expect("record");
    let moves = text
        .lines()
        .filter(|l| l.contains(",1008,Move,true,"))
        .count();
    let sent = usize::try_from(r["moves_sent"].as_u64().expect("sent")).expect("fits");
    assert!(sent >= 40, "{r}");
    assert_eq!(moves, sent, "every Move the SDK sent arrived");
}
