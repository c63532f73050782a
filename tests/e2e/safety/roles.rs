//! A script must not undo a person's e-stop. The attack: an authenticated
//! script that polls `/api/state`, sees `estopped`, resets naming the
//! press number it read there and starts again undid a dashboard e-stop
//! 10 times of 10 (the press number stops blind and stale resets, not a
//! careless loop). Now the automation token (`--script-token`) may reset
//! only an e-stop a script pressed; on the robot it starts the controller
//! only while the operator has armed automation, and every e-stop disarms
//! it; a deadman is never a script's.

use std::time::Duration;

use serde_json::{Value, json};
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;

use crate::hardware::rig::Rig;
use crate::support::served::Served;
use crate::support::ws::upgrade_status;

/// The automation token every test server here runs with.
const SCRIPT: &str = "e2e-script-token-9876543210";

async fn as_script(served: &Served, method: &str, path: &str, body: Option<Value>) -> (u16, Value) {
    served.http(method, path, Some(SCRIPT), body).await
}

async fn state(served: &Served) -> Value {
    served.api("GET", "/api/state", None).await.1
}

fn denied(status: u16, body: &Value, what: &str) {
    assert_eq!(status, 403, "{what}: {body}");
    assert_eq!(body["field"], "token", "{what}: {body}");
    assert!(
        body["rule"].as_str().is_some_and(|r| !r.is_empty()),
        "{body}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_careless_script_cannot_undo_a_persons_estop() {
    let served = Served::start_args(&["--script-token", SCRIPT]);
    let (status, body) = served
        .api("POST", "/api/control/start", Some(json!({})))
        .await;
    assert_eq!(status, 200, "{body}");
    let (status, body) = served
        .api(
            "POST",
            "/api/control/estop",
            Some(json!({"source": "dashboard"})),
        )
        .await;
    assert_eq!(status, 200, "{body}");
    let pressed = body["estop"]["seq"].as_u64().expect("seq");
    // `if estopped: reset(estop.seq); start()`, ten times, as a batch
    // script that wants to look robust would.
    for round in 0..10 {
        let (_, s) = as_script(&served, "GET", "/api/state", None).await;
        assert_eq!(s["control"], "estopped", "round {round}: {s}");
        let seq = s["estop"]["seq"].clone();
        let (status, body) = as_script(
            &served,
            "POST",
            "/api/control/reset",
            Some(json!({"estop": seq})),
        )
        .await;
        denied(status, &body, "a script's reset of the dashboard's e-stop");
        let (status, body) =
            as_script(&served, "POST", "/api/control/start", Some(json!({}))).await;
        assert_eq!(status, 409, "round {round}: the latch holds: {body}");
    }
    let s = state(&served).await;
    assert_eq!(s["control"], "estopped", "{s}");
    assert_eq!(s["estop"]["seq"], pressed, "still the person's press: {s}");
    // The operator clears it; a script's own e-stop the script may clear.
    let (status, body) = served
        .api(
            "POST",
            "/api/control/reset",
            Some(json!({"estop": pressed})),
        )
        .await;
    assert_eq!(status, 200, "{body}");
    let (status, body) = as_script(&served, "POST", "/api/control/estop", Some(json!({}))).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(
        body["estop"]["source"], "script",
        "the token decides: {body}"
    );
    // Even one that names another source is a script's.
    let (status, body) = as_script(
        &served,
        "POST",
        "/api/control/estop",
        Some(json!({"source": "dashboard"})),
    )
    .await;
    assert_eq!(
        (status, &body["estop"]["source"]),
        (200, &json!("script")),
        "{body}"
    );
    let seq = body["estop"]["seq"].clone();
    let (status, body) = as_script(
        &served,
        "POST",
        "/api/control/reset",
        Some(json!({"estop": seq})),
    )
    .await;
    assert_eq!(status, 200, "a script resets its own press: {body}");
    // Drive by hand is a person's, and so is arming.
    let (status, body) = as_script(&served, "POST", "/api/control/manual", Some(json!({}))).await;
    denied(status, &body, "manual drive");
    let (status, body) = as_script(&served, "POST", "/api/automation/arm", Some(json!({}))).await;
    denied(status, &body, "arming");
    let status = upgrade_status(&served.addr, &format!("/ws/drive?token={SCRIPT}"), "").await;
    assert!(status.contains(" 403 "), "the drive socket: {status}");
    // On the simulator a script starts unarmed.
    let (status, body) = as_script(&served, "POST", "/api/control/start", Some(json!({}))).await;
    assert_eq!(status, 200, "{body}");
    let s = state(&served).await;
    assert_eq!(
        s["automation"],
        json!({"armed": false, "required": false}),
        "{s}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn on_the_robot_a_script_starts_only_armed_and_every_estop_disarms() {
    let rig = Rig::start_with(
        FakeGo1Config::default(),
        FakeMightyConfig::default(),
        &["--script-token", SCRIPT],
    );
    let served = &rig.served;
    // Links up first: a start needs them.
    for _ in 0..500 {
        let s = state(served).await;
        if s["links"]["robot"] == "ok" && s["links"]["sensor"] == "ok" {
            break;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let (status, body) = as_script(served, "POST", "/api/control/start", Some(json!({}))).await;
    denied(status, &body, "an unarmed script's start on the robot");
    assert_eq!(state(served).await["control"], "idle");
    let (status, body) = served
        .api("POST", "/api/automation/arm", Some(json!({})))
        .await;
    assert_eq!((status, &body["armed"]), (200, &json!(true)), "{body}");
    assert_eq!(state(served).await["automation"]["armed"], true);
    // The robot's first live start also waits for the pre-flight: the
    // operator clears it, as at the robot; the script's authority is
    // what this test is about.
    crate::hardware::rig::clear_preflight(served).await;
    // Armed, the script starts it. The stand-in cup's first samples can
    // halt a start at once by a link fault (the hardware rig's
    // `start_running` retries alike); a halt leaves automation armed.
    let mut running = false;
    for _ in 0..5 {
        let (status, body) = as_script(served, "POST", "/api/control/start", Some(json!({}))).await;
        assert_eq!(status, 200, "armed: {body}");
        tokio::time::sleep(Duration::from_millis(50)).await;
        if state(served).await["control"] == "running" {
            running = true;
            break;
        }
    }
    assert!(
        running,
        "the armed script's start never ran: {}",
        state(served).await
    );
    // The script's own e-stop disarms too; its reset is its own to make,
    // but the start after it is not.
    let (status, body) = as_script(served, "POST", "/api/control/estop", Some(json!({}))).await;
    assert_eq!(status, 200, "{body}");
    let s = state(served).await;
    assert_eq!(s["automation"]["armed"], false, "every e-stop disarms: {s}");
    let seq = body["estop"]["seq"].clone();
    let (status, body) = as_script(
        served,
        "POST",
        "/api/control/reset",
        Some(json!({"estop": seq})),
    )
    .await;
    assert_eq!(status, 200, "{body}");
    let (status, body) = as_script(served, "POST", "/api/control/start", Some(json!({}))).await;
    denied(status, &body, "a start after the e-stop disarmed");
    // Only the operator re-arms; a person's e-stop disarms as well.
    let (status, body) = as_script(served, "POST", "/api/automation/arm", Some(json!({}))).await;
    denied(status, &body, "a script arming itself");
    let (status, _) = served
        .api("POST", "/api/automation/arm", Some(json!({})))
        .await;
    assert_eq!(status, 200);
    let (status, _) = served
        .api(
            "POST",
            "/api/control/estop",
            Some(json!({"source": "dashboard"})),
        )
        .await;
    assert_eq!(status, 200);
    assert_eq!(state(served).await["automation"]["armed"], false);
}
