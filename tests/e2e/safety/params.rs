//! Regression tests: parameters without an envelope.
//! On main before the fix `{"v_max_xy": 100, "omega_max": 100}` was taken
//! (the Go1 got its trot maximum), ζ = D = 1e-200 made every command NaN,
//! and `{"f0": null}` answered 200 and changed nothing. Now each is refused
//! naming the field, nothing changes, and the robot's command stays finite
//! and within the limits in force (DESIGN §8, "Envelopes").

use std::time::Duration;

use serde_json::{Value, json};

use crate::support::http::request_async;
use crate::support::served::{Served, TOKEN};
use crate::support::ws::records_for;

/// Keeps the operator's hand pulling on the object (the sim zeroes it
/// after 200 ms), so the robot moves while the patches arrive.
fn keep_pulling(served: &Served) -> tokio::task::JoinHandle<()> {
    let addr = served.addr.clone();
    tokio::spawn(async move {
        loop {
            request_async(
                &addr,
                "POST",
                "/api/sim/hand",
                Some(TOKEN),
                Some(json!({"fx": 40.0})),
            )
            .await;
            tokio::time::sleep(Duration::from_millis(40)).await;
        }
    })
}

/// A refused body: the status, the field named, and what the rule says.
struct Refused {
    body: Value,
    status: u16,
    field: &'static str,
    rule: &'static str,
}

/// With the robot following a pull, PATCHes each body: each is refused
/// naming its field, GET /api/params is unchanged after each, and every
/// command the loop sent meanwhile and for 1.5 s after is a number within
/// the limits in force, the mode still `running`.
async fn refused_and_the_command_stays_bounded(cases: &[Refused]) {
    let served = Served::start();
    let (mut ws, _) = served.telemetry("").await;
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200, "{body}");
    let pull = keep_pulling(&served);
    let (status, before) = served.api("GET", "/api/params", None).await;
    assert_eq!(status, 200, "{before}");
    for case in cases {
        let body = &case.body;
        let (got, err) = served.api("PATCH", "/api/params", Some(body.clone())).await;
        assert_eq!(got, case.status, "{body}: {err}");
        if case.status == 422 {
            assert_eq!(err["field"], case.field, "{body}: {err}");
            let rule = err["rule"].as_str().unwrap_or_default();
            assert!(rule.contains(case.rule), "{body}: {err}");
        } else {
            let error = err["error"].as_str().unwrap_or_default();
            assert!(
                error.contains(&format!("`{}`", case.field)),
                "{body}: {err}"
            );
        }
        let (_, now) = served.api("GET", "/api/params", None).await;
        assert_eq!(now, before, "{body} changed nothing");
    }

    // A NaN command would go out as null; none may, nor any over the limit.
    let records = records_for(&mut ws, Duration::from_millis(1500)).await;
    pull.abort();
    assert!(records.len() > 100, "{} records", records.len());
    let limits = [
        before["v_max_xy"].as_f64().expect("v_max_xy"),
        before["v_max_xy"].as_f64().expect("v_max_xy"),
        before["omega_max"].as_f64().expect("omega_max"),
    ];
    let mut peak: f64 = 0.0;
    for r in &records {
        for (j, limit) in limits.iter().enumerate() {
            let v = r["v"][j]
                .as_f64()
                .unwrap_or_else(|| panic!("a non-finite command: {r}"));
            assert!(v.abs() <= limit + 1e-12, "over the limit: {r}");
        }
        peak = peak.max(r["v"][0].as_f64().unwrap_or_default());
    }
    assert!(peak > 0.05, "the robot was following the pull: {peak}");
    assert_eq!(
        records.last().expect("records")["control"],
        "running",
        "refusals never stop or move the robot"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn speed_limits_above_the_go1s_are_refused() {
    refused_and_the_command_stays_bounded(&[
        Refused {
            body: json!({"v_max_xy": 100, "omega_max": 100}),
            status: 422,
            field: "v_max_xy",
            rule: "must be at most 1.0 m/s",
        },
        Refused {
            body: json!({"omega_max": 100}),
            status: 422,
            field: "omega_max",
            rule: "must be at most 4.0 rad/s",
        },
    ])
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn damping_that_makes_the_zoh_step_nan_is_refused() {
    refused_and_the_command_stays_bounded(&[
        Refused {
            body: json!({"zeta_low": 1e-200, "zeta_high": 1e-200, "damping_xy": 1e-200}),
            status: 422,
            field: "damping_xy",
            rule: "must be at least 1.0 N·s/m",
        },
        Refused {
            body: json!({"zeta_low": 1e-200, "zeta_high": 1e-200}),
            status: 422,
            field: "zeta_low",
            rule: "must be at least 0.01",
        },
    ])
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn null_is_refused_naming_the_field() {
    refused_and_the_command_stays_bounded(&[
        Refused {
            body: json!({"f0": null}),
            status: 422,
            field: "f0",
            rule: "null",
        },
        Refused {
            body: json!({"k2": 2.0, "zeta_high": null}),
            status: 422,
            field: "zeta_high",
            rule: "null",
        },
        // There is no invalid boolean to validate: a JSON error naming it.
        Refused {
            body: json!({"bap": null}),
            status: 400,
            field: "bap",
            rule: "",
        },
    ])
    .await;
}

/// The predictive BAP: its constants have envelopes and `bap_mode`
/// is one of three names; each refusal names its field and changes
/// nothing while the robot follows a pull.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn predictive_bap_constants_and_an_unknown_bap_mode_are_refused() {
    refused_and_the_command_stays_bounded(&[
        Refused {
            body: json!({"bap_mode": "predictive", "s_hat": 0.5}),
            status: 422,
            field: "s_hat",
            rule: "must be at least 1.0 N/rad",
        },
        Refused {
            body: json!({"tau_hat": 0.001}),
            status: 422,
            field: "tau_hat",
            rule: "must be at least 0.002 s",
        },
        Refused {
            body: json!({"bap_mode": "Paper"}),
            status: 400,
            field: "bap_mode",
            rule: "",
        },
        Refused {
            body: json!({"bap_mode": null}),
            status: 400,
            field: "bap_mode",
            rule: "",
        },
    ])
    .await;
}
