//! What reaches the robot: HighCmd velocities equal the controller's output
//! for the sensor lines sent; corrupted HighStates are counted and ignored;
//! raw pressures can be recorded for calibration.

use std::time::Duration;

use serde_json::json;
use tandem_core::admittance::{Controller, ControllerInput};
use tandem_core::go1::CrcForm;
use tandem_core::mighty::{Calibration, WrenchMap, format_line, parse_line};
use tandem_core::params::{DampingMode, Params};
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tandem_standins::simulated_cup::{CupInput, SimulatedCup};

use super::rig::{Rig, f, records_for, records_until, start_running, v_of, walk_velocity};

const PULL: CupInput = CupInput {
    pull_n: 10.0,
    turn_nm: 0.1,
    chamber_forces_n: None,
    vacuum_lost: false,
};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn high_cmd_velocities_equal_the_controller_output_for_the_lines_sent() {
    let rig = Rig::start(
        FakeGo1Config::default(),
        FakeMightyConfig {
            initial: PULL,
            ..FakeMightyConfig::default()
        },
    );
    // ζ = ζ_high keeps v below v_max, so every tick's command differs.
    let (status, _) = rig
        .served
        .api_text(
            "PATCH",
            "/api/params",
            Some(json!({"damping_mode": "high"})),
        )
        .await;
    assert_eq!(status, 200);
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let records = records_for(&mut ws, Duration::from_millis(1500)).await;
    let running: Vec<_> = records
        .iter()
        .filter(|r| r["control"] == "running")
        .collect();
    assert!(running.len() > 500, "{} running ticks", running.len());

    // (1) u_h is what the cup's lines say, through the calibration.
    let line = format_line(&SimulatedCup::new(Calibration::default(), 0.0, 1).pressures(&PULL));
    let cal = Calibration::default();
    let forces = cal.chamber_forces(&parse_line(&line).expect("line"));
    let u_h = WrenchMap::default().apply(&forces);
    for r in &running {
        for i in 0..3 {
            assert!((f(&r["u_h"][i]) - u_h[i]).abs() < 1e-9, "{r}");
        }
    }
    // A pull under the start guard (13 N), as a start needs.
    assert!(u_h[0] > 8.0 && u_h[2] > 0.09, "{u_h:?}");

    // (2) The server's commands are an independent controller's output.
    let params = Params {
        damping_mode: DampingMode::High,
        ..Params::default()
    };
    let mut controller = Controller::new(params).expect("params");
    for r in &running {
        let out = controller.step(&ControllerInput {
            u_h: std::array::from_fn(|i| f(&r["u_h"][i])),
            f: std::array::from_fn(|i| f(&r["f"][i])),
            dt_s: f(&r["dt"]),
        });
        assert_eq!(out.v, v_of(r), "tick {}", r["seq"]);
    }

    // (3) Every running tick's command went out as a HighCmd, in order.
    let sent: Vec<[f32; 3]> = rig
        .robot
        .commands()
        .iter()
        .filter_map(walk_velocity)
        .collect();
    let mut at = 0;
    let mut matched = 0;
    for r in &running {
        let v = v_of(r).map(|x| x as f32);
        if let Some(k) = sent[at..].iter().take(8).position(|c| *c == v) {
            at += k + 1;
            matched += 1;
        }
    }
    assert!(
        matched * 100 >= running.len() * 99,
        "{matched} of {} running ticks found among the HighCmds",
        running.len()
    );
    assert!(sent.iter().all(|v| v[0] >= 0.0 && v[0] < 1.0));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn corrupted_high_states_are_counted_and_ignored() {
    let rig = Rig::start(
        FakeGo1Config {
            corrupt_every: 4,
            crc_form: CrcForm::Encrypted,
            ..FakeGo1Config::default()
        },
        FakeMightyConfig {
            initial: PULL,
            ..FakeMightyConfig::default()
        },
    );
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let records = records_for(&mut ws, Duration::from_millis(800)).await;
    let records: Vec<_> = records
        .into_iter()
        .skip_while(|r| r["control"] != "running")
        .collect();
    assert!(records.len() > 300);
    // A quarter of the states are bad, yet the link stays ok and the robot walks.
    assert!(
        records.iter().all(|r| r["robot_link"] == "ok"),
        "link alarm"
    );
    assert!(records.iter().any(|r| f(&r["v"][0]) > 0.1));
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    let robot = &state["hardware"]["robot"];
    let (crc, good) = (f(&robot["crc_errors"]), f(&robot["good"]));
    assert!(crc > 50.0, "{robot}");
    assert!((good / (good + crc) - 0.75).abs() < 0.05, "{robot}");
    assert_eq!(f(&robot["bad_length"]) + f(&robot["bad_head"]), 0.0);
    assert_eq!(state["control"], "running");
    // The robot's own state shows through: it walks forward.
    assert!(f(&robot["velocity"][0]) > 0.05, "{robot}");
    let _ = records_until(&mut ws, Duration::from_secs(2), |r| {
        f(&r["robot_pose"][0]) > 0.0
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn raw_pressures_are_recorded_for_calibration() {
    let rig = Rig::start(
        FakeGo1Config::default(),
        FakeMightyConfig {
            rate_hz: 50.0,
            ..FakeMightyConfig::default()
        },
    );
    let (status, csv) = rig
        .served
        .api_text(
            "POST",
            "/api/calibration/record",
            Some(json!({"duration_s": 0.5})),
        )
        .await;
    assert_eq!(status, 200, "{csv}");
    let samples = tandem_core::mighty::pressure_csv::read_pressures(csv.as_bytes()).expect("csv");
    assert!(
        (15..=30).contains(&samples.len()),
        "{} samples",
        samples.len()
    );
    let cal = Calibration::default();
    assert!(samples.iter().all(|p| cal.chamber_forces(p) == [0.0; 4]));
    let (status, body) = rig
        .served
        .api_text(
            "POST",
            "/api/calibration/record",
            Some(json!({"duration_s": 0})),
        )
        .await;
    assert_eq!(status, 422, "{body}");
    assert!(body.contains("duration_s"));
}
