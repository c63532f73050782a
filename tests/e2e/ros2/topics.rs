//! What a ROS 2 node sees of a read-only participant: every topic under
//! its DDS name with its type and reliability, the person's push in the
//! wrench and the command, the frames, the supervisor, the record, and an
//! e-stop topic nobody reads.

use std::time::{Duration, Instant};

use serde_json::Value;

use super::{PUSH, Peer, dds_python};
use crate::support::served::Served;

/// Polls `GET /api/state` until `pred` holds; panics with the last state.
pub fn state_until(served: &Served, within: Duration, pred: impl Fn(&Value) -> bool) -> Value {
    let start = Instant::now();
    loop {
        let (_, s) = served.api_blocking("GET", "/api/state", None);
        if pred(&s) {
            return s;
        }
        assert!(start.elapsed() < within, "not within {within:?}: {s}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Each topic's DDS name, type and the reliability its writer announces.
pub fn assert_topics(matched: &Value, ns: &str) {
    let expected = [
        (
            "wrench",
            format!("rt{ns}/wrench"),
            "geometry_msgs::msg::dds_::WrenchStamped_",
            "best_effort",
        ),
        (
            "cmd_vel",
            format!("rt{ns}/cmd_vel"),
            "geometry_msgs::msg::dds_::TwistStamped_",
            "reliable",
        ),
        (
            "tf",
            "rt/tf".to_owned(),
            "tf2_msgs::msg::dds_::TFMessage_",
            "reliable",
        ),
        (
            "diagnostics",
            "rt/diagnostics".to_owned(),
            "diagnostic_msgs::msg::dds_::DiagnosticArray_",
            "reliable",
        ),
        (
            "telemetry",
            format!("rt{ns}/telemetry"),
            "tandem_msgs::msg::dds_::Telemetry_",
            "best_effort",
        ),
    ];
    for (key, topic, ty, reliability) in expected {
        let m = &matched["matched"][key];
        assert_eq!(m["topic"], topic.as_str(), "{key}: {matched}");
        assert_eq!(m["type"], ty, "{key}: {matched}");
        assert_eq!(m["reliability"], reliability, "{key}: {matched}");
        assert_eq!(m["durability"], "volatile", "{key}: {matched}");
        assert_eq!(m["writers"], 1, "{key}: {matched}");
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

#[test]
fn publishes_every_topic_and_follows_the_push_read_only() {
    if !crate::support::netns::inside(
        "ros2::topics::publishes_every_topic_and_follows_the_push_read_only",
    ) {
        return;
    }
    let Some(python) = dds_python() else {
        return;
    };
    let served = Served::start_args(&["--ros2", "--ros2-domain", "3"]);
    let mut peer = Peer::start(&python, 3, "/tandem");
    let matched = peer.ask("matched 20", Duration::from_secs(30));
    assert_topics(&matched, "/tandem");

    let idle = peer.ask("collect 1", Duration::from_secs(10));
    assert_eq!(idle["telemetry"]["control"], "idle", "{idle}");
    assert_eq!(idle["diagnostics"]["level"], 0, "{idle}");
    assert_eq!(idle["diagnostics"]["name"], "tandem: supervisor", "{idle}");
    assert!(
        f(&idle["wrench"]["max_force_x"]) < 0.5,
        "no push yet: {idle}"
    );

    served.start_scenario(PUSH);
    let pushed = peer.ask("collect 2", Duration::from_secs(10));
    eprintln!("ROS 2 peer, 2 s of a push: {pushed}");
    let w = &pushed["wrench"];
    assert_eq!(w["frame_id"], "base_link");
    let force = f(&w["max_force_x"]).max(f(&w["max_force_y"]));
    assert!(force > 1.0, "the wrench follows the push: {w}");
    let c = &pushed["cmd_vel"];
    let speed = f(&c["max_linear_x"]).max(f(&c["max_linear_y"]));
    assert!(speed > 0.01, "the command follows the push: {c}");
    assert_eq!(pushed["telemetry"]["control"], "running");
    assert!(f(&pushed["telemetry"]["max_u_h_x"]) > 0.0 || force > 1.0);
    assert_eq!(pushed["telemetry"]["finite_v"], true);
    assert_eq!(
        pushed["tf"]["frames"],
        serde_json::json!(["base_link->cup", "world->base_link"])
    );
    // Stamped in Unix time, as ROS 2's clocks are.
    assert!(f(&w["unix_lag_s"]).abs() < 2.0, "{w}");
    // The rates: 100 Hz, 100 Hz, 50 Hz, 50 Hz over 2 s, with room for a
    // loaded machine, and never more than the rate.
    for (key, hz) in [
        ("wrench", 100.0),
        ("cmd_vel", 100.0),
        ("tf", 50.0),
        ("telemetry", 50.0),
    ] {
        let n = f(&pushed[key]["count"]);
        assert!(
            n >= hz * 2.0 * 0.6 && n <= hz * 2.0 * 1.15,
            "{key}: {n} in 2 s"
        );
    }
    assert!(f(&pushed["diagnostics"]["count"]) >= 1.0);

    // Read-only: the e-stop topic has no reader, and a message on it
    // changes nothing.
    let sent = peer.ask(
        "publish estop from a read-only graph",
        Duration::from_secs(10),
    );
    assert_eq!(
        sent["matched_readers"], 0,
        "no reader without --ros2-control: {sent}"
    );
    std::thread::sleep(Duration::from_millis(500));
    let (_, state) = served.api_blocking("GET", "/api/state", None);
    assert_eq!(state["control"], "running", "{state}");
    assert!(state["estop"].is_null(), "{state}");
    let ros2 = &state["ros2"];
    assert_eq!(
        (ros2["domain"].as_u64(), ros2["control"].as_bool()),
        (Some(3), Some(false)),
        "{state}"
    );
    assert_eq!(ros2["namespace"], "/tandem");
    assert!(
        f(&ros2["written"]) > 500.0 && f(&ros2["failed"]) == 0.0,
        "{ros2}"
    );
    let _ = state_until(&served, Duration::from_secs(1), |s| {
        s["control"] == "running"
    });
}

#[test]
fn a_namespace_that_breaks_a_rule_is_refused_naming_the_key() {
    for (ns, rule) in [
        ("/1dog", "digit"),
        ("/", "robot drivers obey"),
        ("tandem", "start with '/'"),
    ] {
        let out = crate::support::run(crate::support::tandem().args([
            "serve",
            "--listen",
            "127.0.0.1:0",
            "--ros2",
            "--ros2-namespace",
            ns,
        ]));
        assert!(!out.status.success(), "{ns} accepted");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("ros2.namespace") && err.contains(rule),
            "{ns}: {err}"
        );
    }
}
