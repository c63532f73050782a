//! Token, parameters, configuration and backend refusals.

use super::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn token_required_401_without() {
    let served = Served::start();
    assert_eq!(served.http("GET", "/api/health", None, None).await.0, 200);
    let (status, body) = served.http("GET", "/api/state", None, None).await;
    assert_eq!(status, 401);
    assert!(body["error"].is_string());
    assert_eq!(
        served
            .http("GET", "/api/state", Some("wrong-token-xyz"), None)
            .await
            .0,
        401
    );
    assert_eq!(
        served
            .http("POST", "/api/control/start", None, None)
            .await
            .0,
        401
    );
    let (status, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(status, 200);
    assert_eq!(
        state["control"], "idle",
        "the unauthorised start changed nothing"
    );
    assert_eq!(
        served
            .http("GET", &format!("/api/state?token={TOKEN}"), None, None)
            .await
            .0,
        200
    );
    let bad_ws = tokio_tungstenite::connect_async(format!(
        "ws://{}/ws/telemetry?token=nope-nope",
        served.addr
    ))
    .await;
    assert!(bad_ws.is_err(), "the WebSocket needs the token too");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn patch_then_get_round_trip_and_invalid_patch_changes_nothing() {
    let served = Served::start();
    let (status, body) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"zeta_low": 0.3, "bap": false, "damping_mode": "low"})),
        )
        .await;
    assert_eq!(status, 200, "{body}");
    let (_, params) = served.api("GET", "/api/params", None).await;
    assert_eq!(params["zeta_low"], 0.3);
    assert_eq!(params["bap"], false);
    assert_eq!(params["damping_mode"], "low");
    assert_eq!(
        params["mass_xy"], 13.0,
        "untouched fields keep their values"
    );

    let (status, err) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"zeta_low": 0.5, "mass_xy": 0.0})),
        )
        .await;
    assert_eq!(status, 422, "{err}");
    assert_eq!(err["field"], "mass_xy");
    assert_eq!(err["rule"], "must be finite and > 0");
    let (status, err) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"zeta_low": 0.5, "mass": 1.0})),
        )
        .await;
    assert_eq!(status, 400, "{err}");
    assert_eq!(err["field"], "mass");
    let (_, after) = served.api("GET", "/api/params", None).await;
    assert_eq!(after, params, "nothing applied");
}

#[test]
fn unknown_config_key_is_an_error_naming_it() {
    let scratch = Scratch::new("serve-config");
    let path = scratch.path("bad.toml");
    std::fs::write(&path, "[control]\nperiod_us = 2000\nspeed = 3\n").expect("write");
    let out = tandem()
        .args(["serve", "--listen", "127.0.0.1:0", "--config"])
        .arg(&path)
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("speed"), "{err}");
}

#[test]
fn the_go1_backend_refuses_to_start_without_its_serial_port() {
    // Loopback robot and a port that does not exist: nothing leaves the machine.
    let out = tandem()
        .args(["serve", "--listen", "127.0.0.1:0", "--backend", "go1"])
        .args(["--robot", "127.0.0.1:9", "--local-port", "0"])
        .args(["--sensor", "/nonexistent/ttyACM9"])
        .output()
        .expect("run");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("go1") && err.contains("/nonexistent/ttyACM9"),
        "{err}"
    );
    assert!(
        out.stdout.is_empty(),
        "no URL line for a server that did not start"
    );
}

/// The loop owns the parameters in force: every record names
/// the set it ran with (`params_seq`), a PATCH's reply and `GET
/// /api/params` are that set, and records switch to it at one tick.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_applied_parameter_set_is_the_loops_and_records_name_it() {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    let first = records_until(&mut ws, Duration::from_secs(5), |_| true).await;
    assert_eq!(first.last().expect("a record")["params_seq"], 0);
    let (status, reply) = served
        .api(
            "PATCH",
            "/api/params",
            Some(json!({"bap": false, "k1": 12.5})),
        )
        .await;
    assert_eq!(status, 200, "{reply}");
    assert_eq!(
        (reply["bap"].clone(), reply["k1"].clone()),
        (json!(false), json!(12.5))
    );
    let (_, params) = served.api("GET", "/api/params", None).await;
    assert_eq!(params, reply, "GET /api/params is the applied set");
    let records = records_until(&mut ws, Duration::from_secs(5), |r| {
        r["params_seq"].as_u64().is_some_and(|s| s > 0)
    })
    .await;
    // Before the switch every record ran the old set, from it the new one.
    for r in &records {
        let new = r["params_seq"].as_u64().expect("params_seq") > 0;
        assert_eq!(r["bap"], json!(!new), "{r}");
    }
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["params"], reply, "{state}");
}
