//! The native console's drive transport against the real server:
//! tandem-ui's `NativeApi` (its drive thread and tungstenite) holds
//! a target on `/ws/drive`, enters manual drive once its socket is open,
//! and the robot is commanded forward; letting go returns the server to
//! idle; and a console that stops renewing its hold (a frozen window) is
//! released by its own thread, so the server ends the drive.

use std::time::{Duration, Instant};

use tandem_ui::api::{Api, ControlAction, DriveSocket, Endpoint, NativeApi, Request};

use super::*;

fn state(served: &Served) -> Value {
    served.api_blocking("GET", "/api/state", None).1
}

/// Holds `target` every 20 ms (a frame rate) until the server drives it,
/// asking for manual drive once the drive socket is open.
fn drive(served: &Served, api: &mut NativeApi, epoch: Instant, target: [f64; 3]) {
    let mut asked = false;
    let start = Instant::now();
    let before = state(served)["drive"]["accepted"].as_u64().unwrap_or(0);
    loop {
        api.hold_drive(Some(target), epoch.elapsed().as_secs_f64());
        if !asked && api.drive_link().socket == DriveSocket::Open {
            api.send(Request::Control(ControlAction::Manual));
            asked = true;
        }
        let s = state(served);
        if s["control"] == "manual" && s["drive"]["accepted"].as_u64() > Some(before + 10) {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "not driving: {s}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn until_idle(served: &Served, within: Duration) -> Duration {
    let start = Instant::now();
    loop {
        let s = state(served);
        if s["control"] == "idle" {
            return start.elapsed();
        }
        assert!(start.elapsed() < within, "still {}", s["control"]);
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn the_native_consoles_hold_drives_and_letting_go_or_freezing_ends_the_drive() {
    let served = Served::start();
    let endpoint = Endpoint::new(&served.base_url(), TOKEN);
    let mut api = NativeApi::start(&endpoint, || {}).expect("the console's threads");
    let epoch = Instant::now();
    drive(&served, &mut api, epoch, [0.2, 0.0, 0.0]);
    let link = api.drive_link();
    let hello = link.hello.expect("the server's hello");
    assert!(
        (hello.v_max_xy - 0.3).abs() < 1e-12 && hello.lease_ms == 150,
        "{hello:?}"
    );
    assert!(link.refusal.is_none(), "{link:?}");
    // Let go: the release goes out at once; the ramp from 0.2 m/s takes
    // well under a second.
    api.hold_drive(None, epoch.elapsed().as_secs_f64());
    let took = until_idle(&served, Duration::from_secs(3));
    assert!(took < Duration::from_secs(2), "{took:?}");
    // Again, then freeze: no renewal. The console's own thread lets go
    // after 0.6 s; the server's lease ends the drive; idle follows.
    drive(&served, &mut api, epoch, [0.0, 0.0, 0.3]);
    let took = until_idle(&served, Duration::from_secs(5));
    assert!(
        took >= Duration::from_millis(400) && took < Duration::from_secs(3),
        "a frozen window's drive ends after the renew timeout: {took:?}"
    );
    let refused = state(&served)["drive"]["refused"].as_u64();
    assert_eq!(refused, Some(0), "every target the console sent was valid");
}
