//! The Foxglove port end to end, driven by the protocol's
//! reference client: `@foxglove/ws-protocol`'s `FoxgloveClient` in Node.js
//! (tests/foxglove/client.cjs), once offering each subprotocol. It
//! subscribes to every channel, checks every message against its
//! advertised schema and the 500 Hz stream for gaps, reads and sets the
//! parameters, and calls the services; the effects are checked over
//! REST. The handshake and hostile clients are in [`hostile`], the loop's
//! lateness with 20 Foxglove and 20 dashboard clients in [`load`].

mod hostile;
mod load;

use std::process::{Command, Stdio};
use std::time::Instant;

use super::*;
use crate::support::foxglove_client;

/// A WebSocket to the Foxglove port `url`, offering `subprotocol`.
pub(super) async fn connect_foxglove(url: &str, subprotocol: &str) -> crate::support::ws::Ws {
    crate::support::ws::foxglove(url, subprotocol)
        .await
        .unwrap_or_else(|status| panic!("Foxglove upgrade answered {status}"))
}

/// Runs the reference client against `served`; its JSON report. Panics
/// with its failures when a check failed.
fn reference_client(
    dir: &std::path::Path,
    served: &Served,
    subprotocol: &str,
    mode: &str,
) -> Value {
    let ws = served.foxglove.as_deref().expect("a Foxglove port");
    let out = Command::new("node")
        .current_dir(dir)
        .args([
            "client.cjs",
            ws,
            &served.base_url(),
            TOKEN,
            subprotocol,
            mode,
            "3",
        ])
        .stdin(Stdio::null())
        .output()
        .expect("node");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let report: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "{e}: stdout {stdout}, stderr {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert!(
        out.status.success() && report["failures"].as_array().is_some_and(Vec::is_empty),
        "{subprotocol} {mode}: {:#}",
        report["failures"]
    );
    assert_eq!(report["subprotocol"], subprotocol);
    report
}

#[test]
fn the_reference_client_streams_sets_and_estops_over_each_subprotocol() {
    let Some(dir) = foxglove_client() else {
        return;
    };
    let _turn = crate::support::heavy();
    let scratch = Scratch::new("foxglove-control");
    let dir_arg = scratch.path("rec");
    let served = Served::start_args(&[
        "--foxglove",
        "127.0.0.1:0",
        "--foxglove-control",
        "--recordings",
        dir_arg.to_str().expect("utf-8"),
    ]);
    for subprotocol in ["foxglove.sdk.v1", "foxglove.websocket.v1"] {
        let report = reference_client(&dir, &served, subprotocol, "control");
        // Every channel of the recordings, and the well-known scene.
        for topic in tandem_core::foxglove::channels::channels().map(|c| c.topic) {
            assert!(
                report["topics"]
                    .as_array()
                    .expect("topics")
                    .iter()
                    .any(|t| t == topic),
                "{topic}: {}",
                report["topics"]
            );
        }
        assert_eq!(
            report["parameters"], 22,
            "DESIGN §6's 16 numbers, bap and damping_mode; the predictive barrier's s_hat, b_hat, tau_hat and bap_mode"
        );
        assert!(
            report["refusal"]
                .as_str()
                .expect("refusal")
                .contains("v_max_xy"),
            "{report}"
        );
        assert!(
            report["reset_while_running"]
                .as_str()
                .expect("refusal")
                .contains("rule"),
            "{report}"
        );
        assert_eq!(report["foxglove_state"]["control"], true);
        assert!(
            report["foxglove_state"]["clients"].as_u64() >= Some(1),
            "{report}"
        );
    }
    // Each run's start … e-stop is a trial; its MCAP file has the same
    // well-known channels, and the e-stop pressed from Foxglove is its
    // event, with that source, on /events and /log.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mcap = loop {
        let (_, list) = served.api_blocking("GET", "/api/recordings", None);
        let first = list["recordings"]
            .as_array()
            .and_then(|r| r.first().cloned());
        let summary = first.as_ref().and_then(|r| {
            let bytes =
                std::fs::read(dir_arg.join(format!("{}.mcap", r["name"].as_str()?))).ok()?;
            mcap::Summary::read(&bytes).ok().flatten().map(|_| bytes)
        });
        if let Some(bytes) = summary {
            break bytes;
        }
        assert!(Instant::now() < deadline, "no finished recording: {list}");
        std::thread::sleep(Duration::from_millis(100));
    };
    let messages: Vec<_> = mcap::MessageStream::new(&mcap)
        .expect("mcap")
        .collect::<Result<_, _>>()
        .expect("messages");
    for topic in ["/tf", "/scene", "/log", "/events"] {
        assert!(
            messages.iter().any(|m| m.channel.topic == topic),
            "{topic} in the recording"
        );
    }
    assert!(messages.iter().any(|m| {
        m.channel.topic == "/events"
            && serde_json::from_slice::<Value>(&m.data)
                .is_ok_and(|e| e["kind"] == "estop" && e["field"] == "foxglove")
    }));
    assert!(messages.iter().any(|m| {
        m.channel.topic == "/tf"
            && m.channel
                .schema
                .as_ref()
                .is_some_and(|s| s.name == "foxglove.FrameTransform")
    }));
}

#[test]
fn a_read_only_port_refuses_sets_and_every_service_but_the_estop() {
    let Some(dir) = foxglove_client() else {
        return;
    };
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let report = reference_client(&dir, &served, "foxglove.websocket.v1", "readonly");
    assert!(
        report["refusal"]
            .as_str()
            .expect("refusal")
            .contains("read-only"),
        "{report}"
    );
    assert!(
        report["start_refused"]
            .as_str()
            .expect("refusal")
            .contains("--foxglove-control"),
        "{report}"
    );
    assert_eq!(report["foxglove_state"]["control"], false);
}
