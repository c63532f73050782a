//! The server's Start gate: with the go1 backend a live Start is refused
//! (409, naming the check and the rule) until a pre-flight has passed in
//! the server's life or each failed check is overridden with a reason by
//! the operator; the reason opens every later trial's events.

use std::time::Duration;

use serde_json::json;
use tandem_standins::fake_go1::{FakeGo1Config, FakeGo1Peer};
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};

use crate::hardware::rig::{exclusive, serve_go1, start_running};
use crate::support::Scratch;
use crate::support::served::Served;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// The guard serialises whole tests, each on its own runtime.
#[allow(clippy::await_holding_lock)]
async fn start_waits_for_the_preflight_and_overrides_reach_the_trial() {
    let _one = exclusive();
    let robot = FakeGo1Peer::spawn(FakeGo1Config::default(), None).expect("robot");
    // A third of the rate: `sensor_rate` fails, the rest of the cup passes.
    let cup = FakeMighty::start(FakeMightyConfig {
        rate_hz: 3.333,
        ..FakeMightyConfig::default()
    })
    .expect("cup");
    let scratch = Scratch::new("doctor-gate");
    let dir = scratch.path("recordings");
    let served = Served::spawn(&mut serve_go1(
        &robot.local_addr().to_string(),
        cup.slave_path(),
        &["--recordings", dir.to_str().expect("utf-8")],
    ));
    served
        .state_until(Duration::from_secs(10), |s| s["links"]["robot"] == "ok")
        .await;
    let (status, err) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "{err}");
    assert!(
        err["rule"].as_str().expect("rule").contains("pre-flight"),
        "{err}"
    );

    let (status, reply) = served.api("GET", "/api/preflight", None).await;
    assert_eq!(status, 200, "{reply}");
    assert_eq!(reply["required"], true);
    assert_eq!(reply["report"]["first_failed"], "sensor_rate", "{reply:#}");
    assert_eq!(reply["start_allowed"], false);
    let (status, err) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "{err}");
    assert!(
        err["error"]
            .as_str()
            .expect("error")
            .contains("`sensor_rate`"),
        "{err}"
    );

    // Only a failed check, only with a reason, only by the operator.
    let body = |check: &str, reason: &str| Some(json!({"check": check, "reason": reason}));
    let (status, _) = served
        .api(
            "POST",
            "/api/preflight/override",
            body("robot_link", "fine"),
        )
        .await;
    assert_eq!(status, 422, "robot_link passed");
    let (status, _) = served
        .api("POST", "/api/preflight/override", body("sensor_rate", ""))
        .await;
    assert_eq!(status, 422, "no reason");
    let (status, reply) = served
        .api(
            "POST",
            "/api/preflight/override",
            body("sensor_rate", "this cup's firmware streams at 3.3 Hz"),
        )
        .await;
    assert_eq!(status, 200, "{reply}");
    assert_eq!(reply["overrides"][0]["check"], "sensor_rate");
    if reply["start_allowed"] != true {
        // The loop's own figures on a loaded machine may fail too.
        for c in reply["report"]["checks"].as_array().expect("checks") {
            if c["ok"] == false && c["name"] != "sensor_rate" {
                let (status, _) = served
                    .api(
                        "POST",
                        "/api/preflight/override",
                        body(c["name"].as_str().expect("name"), "test machine"),
                    )
                    .await;
                assert_eq!(status, 200);
            }
        }
    }
    start_running(&served).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (status, _) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200);
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let trial = std::fs::read_dir(&dir)
        .expect("recordings")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".trial.json"))
        .expect("a trial file");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&trial).expect("trial")).expect("json");
    let events = record["events"].as_array().expect("events");
    let ov = events
        .iter()
        .find(|e| e["kind"] == "preflight_override" && e["field"] == "sensor_rate")
        .unwrap_or_else(|| panic!("no override event: {events:#?}"));
    assert_eq!(ov["to"], "this cup's firmware streams at 3.3 Hz");
    drop((robot, cup));
}
