//! Regression tests (the e-stop race, and refused requests answered as such):
//! an e-stop is never undone by a request already in flight, every press
//! has a number and a source, a reset must name the latest press and does
//! not restart, and a refused request is answered as refused.

use std::time::Duration;

use serde_json::{Value, json};

use crate::support::served::Served;
use crate::support::ws::records_until;

async fn state(served: &Served) -> Value {
    let (status, body) = served.api("GET", "/api/state", None).await;
    assert_eq!(status, 200, "{body}");
    body
}

/// Back to idle from whatever state: stop, then a reset naming the latest
/// e-stop (if any).
async fn to_idle(served: &Served) {
    served.api("POST", "/api/control/stop", None).await;
    let s = state(served).await;
    let body = s["estop"]["seq"].as_u64().map(|n| json!({ "estop": n }));
    let (status, reply) = served.api("POST", "/api/control/reset", body).await;
    assert_eq!(status, 200, "reset to idle: {reply}");
}

/// The hostile test's race: `stop; reset; (estop & reset; start)`. Before
/// the fix the robot ended `running` in 7 of 10 tries with curl.
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_reset_and_start_racing_an_estop_never_leave_the_robot_running() {
    let served = Served::start();
    let tries = 25;
    for k in 0..tries {
        to_idle(&served).await;
        let (status, reply) = served.api("POST", "/api/control/start", None).await;
        assert_eq!(
            (status, &reply["control"]),
            (200, &json!("running")),
            "{reply}"
        );
        let estop = served.api("POST", "/api/control/estop", None);
        let restart = async {
            // Sent without having seen the e-stop: it names no press.
            let reset = served.api("POST", "/api/control/reset", None).await;
            let start = served.api("POST", "/api/control/start", None).await;
            (reset, start)
        };
        let ((estop_status, estop_reply), ((reset_status, _), (start_status, start_reply))) =
            tokio::join!(estop, restart);
        assert_eq!(estop_status, 200, "the e-stop answers: {estop_reply}");
        let s = state(&served).await;
        assert_eq!(
            s["control"], "estopped",
            "try {k}: reset {reset_status}, start {start_status} {start_reply}, state {s}"
        );
        // A start that was answered 200 ran before the e-stop, truthfully.
        if start_status == 200 {
            assert_eq!(start_reply["control"], "running", "{start_reply}");
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_press_has_a_number_and_a_source_and_only_naming_it_clears_it() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    let (status, first) = served
        .api(
            "POST",
            "/api/control/estop",
            Some(json!({"source": "dashboard"})),
        )
        .await;
    assert_eq!(status, 200, "{first}");
    assert_eq!(first["estop"], json!({"seq": 1, "source": "dashboard"}));
    let (_, second) = served.api("POST", "/api/control/estop", None).await;
    assert_eq!(second["estop"], json!({"seq": 2, "source": "rest"}));
    let s = state(&served).await;
    assert_eq!(
        s["estop"],
        json!({"seq": 2, "source": "rest", "latched": true}),
        "{s}"
    );
    let records = records_until(&mut ws, Duration::from_secs(5), |r| r["estop"]["seq"] == 2).await;
    let last = records.last().expect("a record");
    assert_eq!(last["estop"], json!({"seq": 2, "source": "rest"}));
    assert_eq!(last["control"], "estopped");

    // No number, the older press, a press that never happened: 409, and
    // still latched.
    for body in [None, Some(json!({"estop": 1})), Some(json!({"estop": 3}))] {
        let (status, reply) = served.api("POST", "/api/control/reset", body.clone()).await;
        assert_eq!(status, 409, "{body:?}: {reply}");
        assert!(reply["rule"].is_string(), "{reply}");
        assert_eq!(state(&served).await["control"], "estopped", "{body:?}");
    }
    // A start while latched is refused as such (not 200 "estopped").
    let (status, reply) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 409, "{reply}");
    // Naming the latest press clears it, and the robot stays idle.
    let (status, reply) = served
        .api("POST", "/api/control/reset", Some(json!({"estop": 2})))
        .await;
    assert_eq!(
        (status, &reply["control"]),
        (200, &json!("idle")),
        "{reply}"
    );
    tokio::time::sleep(Duration::from_millis(50)).await;
    let s = state(&served).await;
    assert_eq!(s["control"], "idle", "a reset does not restart: {s}");
    assert_eq!(s["estop"]["latched"], false, "{s}");
    let (status, reply) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(
        (status, &reply["control"]),
        (200, &json!("running")),
        "{reply}"
    );
}

/// A start racing an e-stop is either answered 200 `running` (it ran
/// first) or refused with 409; never 200 with `estopped`.
#[tokio::test(flavor = "multi_thread", worker_threads = 4)]
async fn a_start_the_loop_refused_is_not_answered_200() {
    let served = Served::start();
    for k in 0..20 {
        to_idle(&served).await;
        let (estop, (status, reply)) = tokio::join!(
            served.api("POST", "/api/control/estop", None),
            served.api("POST", "/api/control/start", None)
        );
        assert_eq!(estop.0, 200, "{}", estop.1);
        assert!(
            (status == 200 && reply["control"] == "running") || status == 409,
            "try {k}: {status} {reply}"
        );
    }
}
