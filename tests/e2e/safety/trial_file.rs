//! A PATCH that changes nothing is not recorded: a script re-sending its
//! parameter set at 419 PATCH/s grew `trial.json` to 15.9 MB in 60 s, one
//! applied "params" command per PATCH. Now only a change is applied and
//! recorded.

use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::support::Scratch;
use crate::support::served::Served;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_patch_that_changes_nothing_is_not_applied_or_recorded() {
    let scratch = Scratch::new("trial-file-patches");
    let dir = scratch.path("recordings");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf-8")]);
    let (status, body) = served.api("POST", "/api/control/start", None).await;
    assert_eq!(status, 200, "{body}");
    let same = json!({"zeta_low": 0.1});
    for _ in 0..200 {
        let (status, body) = served.api("PATCH", "/api/params", Some(same.clone())).await;
        assert_eq!((status, &body["zeta_low"]), (200, &json!(0.1)), "{body}");
    }
    // One real change among them is applied and recorded.
    let (status, body) = served
        .api("PATCH", "/api/params", Some(json!({"zeta_low": 0.2})))
        .await;
    assert_eq!((status, &body["zeta_low"]), (200, &json!(0.2)), "{body}");
    let (status, body) = served.api("POST", "/api/control/stop", None).await;
    assert_eq!(status, 200, "{body}");

    // The trial file, once written whole.
    let start = Instant::now();
    let trial = loop {
        let (_, list) = served.api("GET", "/api/recordings", None).await;
        let name = list["recordings"][0]["name"].as_str().map(str::to_owned);
        if let Some(name) = name {
            let (status, t) = served
                .api("GET", &format!("/api/recordings/{name}"), None)
                .await;
            if status == 200 && t["complete"] == true {
                break t;
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no trial: {list}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    let kinds: Vec<&Value> = trial["commands"]
        .as_array()
        .expect("commands")
        .iter()
        .map(|c| &c["kind"])
        .collect();
    let params = kinds.iter().filter(|k| **k == "params").count();
    assert_eq!(params, 1, "only the change is recorded: {kinds:?}");
}
