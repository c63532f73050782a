//! The predictive BAP's calibration trial as a lab runs it:
//! the person holds the object still, an operator turns the robot back and
//! forth through the manual drive (`/ws/drive`, the deadman held), the
//! drive is recorded as a `manual` trial, and `tandem calibrate bap` fits
//! ŝ, b̂ to that trial's log, writing a patch the running server takes.
//! Against `tandem serve` on the sim backend, whose scripted person holds
//! the end where it is (a translation of 0 m).

use futures_util::SinkExt;
use tandem_core::sim::calibration_trial::YawChirp;
use tandem_core::sim::cup::CHAMBER_SPACING_M;
use tokio_tungstenite::tungstenite::Message;

use super::*;
use crate::support::run;

/// The sim's person, cup and robot for the trial (the translation's
/// firm arm, sampled at 50 Hz, the robot lagging its command by 0.1 s).
const STIFFNESS: f64 = 150.0;
const DAMPING: f64 = 20.0;
const LEVER: f64 = 0.6;
const CUP_OFFSET: f64 = 0.33;

/// Streams the chirp's yaw rate as drive targets at 50 Hz for its length.
async fn turn_back_and_forth(served: &Served, chirp: &YawChirp) {
    let url = format!("ws://{}/ws/drive?token={TOKEN}", served.addr);
    let (mut ws, _hello) = crate::support::ws::connect(&url).await;
    let (status, reply) = served
        .api("POST", "/api/control/manual", Some(json!({})))
        .await;
    assert_eq!(status, 200, "{reply}");
    let t0 = std::time::Instant::now();
    let mut seq = 0u64;
    while t0.elapsed().as_secs_f64() < chirp.duration_s {
        seq += 1;
        let wz = chirp.omega_at(t0.elapsed().as_secs_f64());
        let target = json!({"vx": 0.0, "vy": 0.0, "wz": wz, "seq": seq});
        ws.send(Message::Text(target.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Letting go: the lease runs out and the robot ramps to rest.
    ws.close(None).await.expect("close");
}

/// The name of the first complete trial in `dir` (waits for the recorder).
fn recorded_trial(dir: &std::path::Path) -> String {
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    loop {
        let found = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().ends_with(".trial.json"))
            .filter_map(|e| serde_json::from_slice::<Value>(&std::fs::read(e.path()).ok()?).ok())
            .find(|t| t["complete"] == true);
        if let Some(t) = found {
            assert_eq!(t["kind"], "manual", "{t}");
            return t["name"].as_str().expect("name").to_owned();
        }
        assert!(
            std::time::Instant::now() < deadline,
            "no trial closed in {}",
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// The heavy tests' turn is held for the whole test; no task of this
// test takes it, so waiting on it across awaits cannot deadlock.
#[allow(clippy::await_holding_lock)]
async fn a_drive_that_turns_the_robot_back_and_forth_calibrates_the_predictive_bap() {
    let _turn = crate::support::heavy();
    let scratch = Scratch::new("calibration-trial");
    let dir = scratch.path("rec");
    let served = Served::start_args(&["--recordings", dir.to_str().expect("utf-8")]);
    let scenario = json!({
        "scenario": "translate",
        "distance_m": 0.0,
        "person_stiffness_n_per_m": STIFFNESS,
        "person_damping_ns_per_m": DAMPING,
        "lever_m": LEVER,
        "cup_offset_m": CUP_OFFSET,
        "sensor_hz": 50.0,
        "robot_lag_s": 0.1,
    });
    let (status, reply) = served
        .api("POST", "/api/sim/scenario", Some(scenario))
        .await;
    assert_eq!(status, 200, "{reply}");
    // ±1° from 0.2 to 1.5 Hz in 10 s: within the drive's 0.6 rad/s and
    // 2 rad/s².
    let chirp = YawChirp {
        duration_s: 10.0,
        end_hz: 1.5,
        ..YawChirp::default()
    };
    turn_back_and_forth(&served, &chirp).await;
    let name = recorded_trial(&dir);
    // Records the recorder had to drop on a starved machine (the fit
    // carries such gaps; said here for a failure's reader).
    let (_, list) = served.api("GET", "/api/recordings", None).await;
    eprintln!("recorder dropped {} records", list["dropped"]);
    let patch_path = scratch.path("bap.json");
    let out = run(tandem()
        .args(["calibrate", "bap", "--tau-hat", "0.1", "--trial"])
        .arg(dir.join(&name))
        .arg("--output")
        .arg(&patch_path));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{stdout}");
    let patch: Value =
        serde_json::from_str(&std::fs::read_to_string(&patch_path).expect("the patch"))
            .expect("JSON");
    let num = |k: &str| patch[k].as_f64().unwrap_or_else(|| panic!("{k}: {patch}"));
    // The arm's spring and damper on the end, which the robot's turn
    // moves by R = lever + cup offset per radian, are a moment about the
    // cup of lever · R · (K, D) per radian (per rad/s); the chambers'
    // heading component moves by that over 2b.
    let per = LEVER * (LEVER + CUP_OFFSET) / (2.0 * CHAMBER_SPACING_M);
    let (s_model, b_model) = (STIFFNESS * per, DAMPING * per);
    assert!(
        (num("s_hat") / s_model - 1.0).abs() < 0.15,
        "ŝ {} against {s_model:.0}: {stdout}",
        num("s_hat")
    );
    assert!(
        (num("b_hat") / b_model - 1.0).abs() < 0.3,
        "b̂ {} against {b_model:.0}: {stdout}",
        num("b_hat")
    );
    assert_eq!(num("tau_hat").to_bits(), 0.1f64.to_bits());
    // The server's own fit of the same trial (a script's path) is the
    // CLI's, bit for bit, and applies nothing.
    let (_, before) = served.api("GET", "/api/params", None).await;
    let (status, reply) = served
        .api(
            "POST",
            "/api/calibration/bap",
            Some(json!({"trial": name, "tau_hat": 0.1})),
        )
        .await;
    assert_eq!(status, 200, "{reply}");
    for k in ["s_hat", "b_hat", "tau_hat"] {
        assert_eq!(
            reply["patch"][k].as_f64().map(f64::to_bits),
            Some(num(k).to_bits()),
            "{k}: {reply} against {patch}"
        );
    }
    assert!(reply["r_squared"].as_f64() > Some(0.99), "{reply}");
    let (_, after) = served.api("GET", "/api/params", None).await;
    assert_eq!(before, after, "a fit applies nothing");
    // Without τ̂ the arm's lag is found from the chambers, to the grid's
    // 10 ms.
    let (status, reply) = served
        .api("POST", "/api/calibration/bap", Some(json!({"trial": name})))
        .await;
    assert_eq!(status, 200, "{reply}");
    let tau = reply["patch"]["tau_hat"].as_f64().expect("tau_hat");
    assert!((tau - 0.1).abs() < 0.011, "{reply}");
    refusals(&served, &scratch, &name, &dir).await;
    // One action fits and applies, through the envelopes: the set the
    // loop applied carries exactly the fit's patch (ŝ, b̂ on their safe
    // side).
    let (status, applied) = served
        .api(
            "POST",
            "/api/calibration/bap",
            Some(json!({"trial": name, "tau_hat": 0.1, "apply": true})),
        )
        .await;
    assert_eq!(status, 200, "{applied}");
    let (_, params) = served.api("GET", "/api/params", None).await;
    for k in ["s_hat", "b_hat", "tau_hat"] {
        let want = applied["patch"][k].as_f64().map(f64::to_bits);
        assert_eq!(
            applied["applied"][k].as_f64().map(f64::to_bits),
            want,
            "{k}: {applied}"
        );
        assert_eq!(params[k].as_f64().map(f64::to_bits), want, "{k}: {params}");
    }
    assert!(
        applied["patch"]["s_hat"].as_f64() >= applied["estimate"][0].as_f64()
            && applied["patch"]["b_hat"].as_f64() <= applied["estimate"][1].as_f64(),
        "the safe side: ŝ up, b̂ down: {applied}"
    );
    // The running server takes the patch with the predictive law on.
    let mut body = patch.clone();
    body["bap_mode"] = "predictive".into();
    let (status, reply) = served.api("PATCH", "/api/params", Some(body)).await;
    assert_eq!(status, 200, "{reply}");
    let (_, params) = served.api("GET", "/api/params", None).await;
    assert_eq!(params["bap_mode"], "predictive", "{params}");
    assert_eq!(params["s_hat"].as_f64(), Some(num("s_hat")), "{params}");
}

/// Bad requests and unusable fits: each a clear error naming its field,
/// nothing changed.
async fn refusals(served: &Served, scratch: &Scratch, name: &str, dir: &std::path::Path) {
    // A log in which the robot stands still, and a BAP-off arc (one way
    // only): nothing to fit, and a fit that is no model of the cup.
    let still = (0..2000)
        .map(|k| {
            format!(
                "{},0.002,0,{1},{1},{1},{1},0\n",
                f64::from(k) * 0.002,
                k / 25
            )
        })
        .collect::<String>();
    let header = "time(sec),dt(sec),omega_z(rad/s),f_1(N),f_2(N),f_3(N),f_4(N),detached\n";
    std::fs::write(dir.join("still.csv"), format!("{header}{still}")).expect("write");
    crate::calibrate_bap::lagging_arc_at(scratch, &dir.join("arc.csv"));
    let (_, before) = served.api("GET", "/api/params", None).await;
    for (body, field) in [
        (json!({"trial": "no-such-trial"}), "trial"),
        (json!({"trial": "../../etc/passwd"}), "trial"),
        (json!({"trial": name, "tau_hat": 0.001}), "tau_hat"),
        (json!({"trial": name, "tau_hat": 5.0}), "tau_hat"),
        (json!({"trial": "still"}), "trial"),
        (json!({"trial": "still", "apply": true}), "trial"),
    ] {
        let (status, reply) = served
            .api("POST", "/api/calibration/bap", Some(body.clone()))
            .await;
        assert_eq!(
            (status, reply["field"].clone()),
            (422, json!(field)),
            "{body}: {reply}"
        );
        assert!(
            reply["rule"].as_str().is_some_and(|r| !r.is_empty()),
            "{reply}"
        );
    }
    let (status, reply) = served
        .api(
            "POST",
            "/api/calibration/bap",
            Some(json!({"trial": "arc"})),
        )
        .await;
    assert_eq!(status, 422, "{reply}");
    assert!(
        ["s_hat", "b_hat", "r_squared"].contains(&reply["field"].as_str().unwrap_or("")),
        "{reply}"
    );
    assert!(
        reply["rule"]
            .as_str()
            .is_some_and(|r| r.contains("nothing to apply")),
        "{reply}"
    );
    let (status, reply) = served
        .api(
            "POST",
            "/api/calibration/bap",
            Some(json!({"trial": name, "s_hat": 1})),
        )
        .await;
    assert_eq!(status, 400, "an unknown field: {reply}");
    let (_, after) = served.api("GET", "/api/params", None).await;
    assert_eq!(before, after, "a refusal changes nothing");
}
