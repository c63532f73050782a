//! Trial labels against the real binary: `PUT|GET /api/trial`,
//! the 422 that names the label and changes nothing, the 400 for an
//! unknown key, and a start that carries labels.

use super::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn trial_labels_round_trip_and_refusals_change_nothing() {
    let served = Served::start();
    let (status, empty) = served.api("GET", "/api/trial", None).await;
    assert_eq!(status, 200, "{empty}");
    assert_eq!(empty, json!({"subject": "", "condition": "", "notes": ""}));
    let labels = json!({"subject": "S07", "condition": "bap on", "notes": "dry cup\nsecond try"});
    let (status, put) = served.api("PUT", "/api/trial", Some(labels.clone())).await;
    assert_eq!((status, &put), (200, &labels));
    assert_eq!(served.api("GET", "/api/trial", None).await.1, labels);

    // 201 characters (of two bytes each): 422 naming `subject`.
    let long = json!({"subject": "é".repeat(201), "condition": "c"});
    let (status, err) = served.api("PUT", "/api/trial", Some(long)).await;
    assert_eq!(status, 422, "{err}");
    assert_eq!(err["field"], "subject");
    assert_eq!(err["rule"], "must be at most 200 characters");
    // 200 of them are fine (characters, not bytes) — checked below.
    let (status, err) = served
        .api(
            "PUT",
            "/api/trial",
            Some(json!({"condition": "bap\u{1b}[31m"})),
        )
        .await;
    assert_eq!(
        (status, err["field"].clone()),
        (422, json!("condition")),
        "{err}"
    );
    let (status, err) = served
        .api(
            "PUT",
            "/api/trial",
            Some(json!({"subject": "S08", "session": 2})),
        )
        .await;
    assert_eq!(
        (status, err["field"].clone()),
        (400, json!("session")),
        "{err}"
    );
    let (_, after) = served.api("GET", "/api/trial", None).await;
    assert_eq!(after, labels, "no refusal changed the labels");

    let most = json!({"subject": "é".repeat(200), "condition": "", "notes": ""});
    let (status, put) = served.api("PUT", "/api/trial", Some(most.clone())).await;
    assert_eq!((status, &put), (200, &most));
    // A PUT is the whole object: the keys left out become "".
    let (_, put) = served
        .api("PUT", "/api/trial", Some(json!({"subject": "S09"})))
        .await;
    assert_eq!(put, json!({"subject": "S09", "condition": "", "notes": ""}));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn trial_labels_ride_on_a_start() {
    let served = Served::start();
    let first = json!({"subject": "S01", "condition": "a", "notes": ""});
    served.api("PUT", "/api/trial", Some(first.clone())).await;
    // Broken labels: 422, nothing queued, labels and mode unchanged.
    let bad = json!({"subject": "S02", "condition": "x".repeat(201)});
    let (status, err) = served.api("POST", "/api/control/start", Some(bad)).await;
    assert_eq!(
        (status, err["field"].clone()),
        (422, json!("condition")),
        "{err}"
    );
    let (status, err) = served
        .api(
            "POST",
            "/api/control/start",
            Some(json!({"subject": "S02", "trial": 1})),
        )
        .await;
    assert_eq!(
        (status, err["field"].clone()),
        (400, json!("trial")),
        "{err}"
    );
    tokio::time::sleep(Duration::from_millis(50)).await;
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "idle", "{state}");
    assert_eq!(served.api("GET", "/api/trial", None).await.1, first);

    // Valid labels: set, then the start runs.
    let second = json!({"subject": "S02", "condition": "bap off", "notes": "n"});
    let (status, reply) = served
        .api("POST", "/api/control/start", Some(second.clone()))
        .await;
    assert_eq!(
        (status, reply["control"].clone()),
        (200, json!("running")),
        "{reply}"
    );
    assert_eq!(served.api("GET", "/api/trial", None).await.1, second);
    let (status, _) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200);
    // An empty body keeps them.
    let (status, _) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200);
    assert_eq!(served.api("GET", "/api/trial", None).await.1, second);
}
