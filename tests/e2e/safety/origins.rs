//! A web page must not reach a door that moves the robot. A sandboxed
//! iframe of any page sends `Origin: null`, a local HTML file `Origin:
//! file://`: a control Foxglove port refused neither, so a page on another
//! local port could start the robot and set its parameters there. Every
//! door (the Foxglove control port, REST, the telemetry and drive sockets)
//! now refuses both unless `[server] allowed_origins` names `file://`,
//! and `null` always; clients that send no `Origin` still pass.

use crate::support::Scratch;
use crate::support::http::request;
use crate::support::served::{Served, TOKEN};
use crate::support::ws::upgrade_status;

fn foxglove_addr(served: &Served) -> String {
    served
        .foxglove
        .as_deref()
        .expect("a Foxglove port")
        .trim_start_matches("ws://")
        .to_owned()
}

const FOXGLOVE: &str = "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn null_and_file_origins_reach_no_door_that_moves_the_robot() {
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0", "--foxglove-control"]);
    let fox = foxglove_addr(&served);
    let api = served.addr.clone();
    for origin in ["null", "file://", "file:///home/lab/attack.html"] {
        let header = format!("Origin: {origin}\r\n");
        let status = upgrade_status(&fox, "/", &format!("{FOXGLOVE}{header}")).await;
        assert!(
            status.contains(" 403 "),
            "Foxglove control, {origin}: {status}"
        );
        for path in [
            format!("/ws/telemetry?token={TOKEN}"),
            format!("/ws/drive?token={TOKEN}"),
        ] {
            let status = upgrade_status(&api, &path, &header).await;
            assert!(status.contains(" 403 "), "{path}, {origin}: {status}");
        }
        let start = request(
            &api,
            "POST",
            "/api/control/start",
            Some(TOKEN),
            None,
            &[("Origin", origin)],
        );
        assert_eq!(start.status, 403, "REST start, {origin}: {}", start.text());
    }
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "idle", "nothing started: {state}");
    // A client that sends no Origin (a desktop app, a script) still passes.
    assert!(upgrade_status(&fox, "/", FOXGLOVE).await.contains(" 101 "));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_lab_may_trust_file_pages_by_name_but_never_null() {
    let dir = Scratch::new("origins-file");
    let config = dir.path("tandem.toml");
    std::fs::write(&config, "[server]\nallowed_origins = [\"file://\"]\n").expect("config");
    let served = Served::start_args(&[
        "--config",
        config.to_str().expect("utf-8"),
        "--foxglove",
        "127.0.0.1:0",
        "--foxglove-control",
    ]);
    let fox = foxglove_addr(&served);
    let file = format!("{FOXGLOVE}Origin: file://\r\n");
    assert!(
        upgrade_status(&fox, "/", &file).await.contains(" 101 "),
        "listed"
    );
    let null = format!("{FOXGLOVE}Origin: null\r\n");
    assert!(
        upgrade_status(&fox, "/", &null).await.contains(" 403 "),
        "null never"
    );
}
