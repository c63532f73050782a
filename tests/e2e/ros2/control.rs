//! The e-stop from ROS 2, with `--ros2-control`: a message on the
//! namespace's `estop` topic latches the e-stop with source `ros2`
//! through the operator layer; nothing on the graph can clear it (a stop
//! is refused while e-stopped, and there is no reset or start topic to
//! write).

use std::time::Duration;

use super::topics::{assert_topics, state_until};
use super::{PUSH, Peer, dds_python};
use crate::support::served::Served;

#[test]
fn the_estop_topic_latches_the_estop_and_ros2_cannot_clear_it() {
    if !crate::support::netns::inside(
        "ros2::control::the_estop_topic_latches_the_estop_and_ros2_cannot_clear_it",
    ) {
        return;
    }
    let Some(python) = dds_python() else {
        return;
    };
    let ns = "/lab/dog_1";
    let served = Served::start_args(&[
        "--ros2",
        "--ros2-domain",
        "42",
        "--ros2-namespace",
        ns,
        "--ros2-control",
    ]);
    let mut peer = Peer::start(&python, 42, ns);
    assert_topics(&peer.ask("matched 20", Duration::from_secs(30)), ns);
    served.start_scenario(PUSH);
    let _ = state_until(&served, Duration::from_secs(5), |s| {
        s["control"] == "running"
    });

    // The round trip as the graph sees it: the write on the e-stop topic,
    // then the first /diagnostics that shows the e-stop latched from ROS 2.
    let rtt = peer.ask("estop_rtt e2e: the person let go", Duration::from_secs(15));
    let rtt_ms = rtt["estop_rtt_ms"]
        .as_f64()
        .unwrap_or_else(|| panic!("the diagnostics never showed the e-stop: {rtt}"));
    eprintln!("ROS 2 e-stop: write → /diagnostics ERROR (source ros2) in {rtt_ms:.1} ms");
    assert!(rtt_ms < 1000.0, "{rtt_ms} ms");
    let state = state_until(&served, Duration::from_secs(1), |s| {
        s["control"] == "estopped"
    });
    assert_eq!(state["estop"]["source"], "ros2", "{state}");
    assert_eq!(state["ros2"]["control"], true, "{state}");
    assert_eq!(state["ros2"]["namespace"], ns, "{state}");
    let seq = state["estop"]["seq"].clone();

    // Nothing from ROS 2 clears it: a stop is refused by the transition
    // table, and no one reads a reset or a start.
    let stop = peer.ask("publish stop e2e", Duration::from_secs(10));
    assert_eq!(stop["matched_readers"], 1, "{stop}");
    for name in ["reset", "start"] {
        let sent = peer.ask(&format!("publish {name} e2e"), Duration::from_secs(10));
        assert_eq!(sent["matched_readers"], 0, "{name} has no reader: {sent}");
    }
    std::thread::sleep(Duration::from_millis(500));
    let (_, state) = served.api_blocking("GET", "/api/state", None);
    assert_eq!(state["control"], "estopped", "{state}");
    assert_eq!(state["estop"]["seq"], seq, "{state}");

    // The graph sees it: the diagnostics and the record name the source.
    let seen = peer.ask("collect 1.5", Duration::from_secs(10));
    assert_eq!(seen["diagnostics"]["level"], 2, "{seen}");
    assert_eq!(
        seen["diagnostics"]["values"]["estop_source"], "ros2",
        "{seen}"
    );
    assert_eq!(seen["telemetry"]["control"], "estopped", "{seen}");
    assert_eq!(seen["telemetry"]["estop_source"], "ros2", "{seen}");
    assert_eq!(
        seen["cmd_vel"]["max_linear_x"], 0.0,
        "zero command while e-stopped: {seen}"
    );
}
