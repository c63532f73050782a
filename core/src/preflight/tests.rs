use super::*;
use crate::protocol::preflight::CheckStatus;

/// The Go1's part of `m`.
fn go1(m: &mut Measurements) -> &mut RobotMeasurement {
    match &mut m.robot {
        RobotLinkMeasurement::Go1(r) => r,
        RobotLinkMeasurement::Go2(_) => panic!("a Go1 measurement"),
    }
}

/// What healthy stand-ins give.
fn healthy() -> Measurements {
    Measurements {
        robot: RobotLinkMeasurement::Go1(RobotMeasurement {
            addr: "127.0.0.1:8082".into(),
            window_s: 2.0,
            sent: 1000,
            received: 1000,
            good: 1000,
            crc_form: Some("encrypted".into()),
            mode: Some(0),
            battery_percent: Some(92),
            commanded_mode: 0,
            level_flag: 0xEE,
            ..RobotMeasurement::default()
        }),
        sensor: SensorMeasurement {
            port: Ok("/dev/pts/3".into()),
            window_s: 3.0,
            expected_hz: 10.0,
            lines_ok: 30,
            mean_residuals: Some([0.3, -0.2, 0.1, 0.0]),
            mean_vacuum: Some(300.0),
            vacuum_lost: Some(false),
            dead_zone: 5.0,
            ..SensorMeasurement::default()
        },
        calibration: CalibrationMeasurement::default(),
        host: HostMeasurement {
            seconds: 5.0,
            ticks: 2500,
            period_us: 2000.0,
            lateness_p99_us: 40.0,
            lateness_max_us: 900.0,
            period_max_us: 2900.0,
            fifo_priority: Some(80),
            memory_locked: true,
            clock: "CLOCK_MONOTONIC".into(),
            ..HostMeasurement::default()
        },
    }
}

/// The names of the checks that were measured and failed.
fn failed(m: &Measurements) -> Vec<String> {
    judge(m)
        .checks
        .into_iter()
        .filter(|c| c.status == CheckStatus::Fail)
        .map(|c| c.name)
        .collect()
}

#[test]
fn healthy_measurements_pass_every_named_check_in_order() {
    let report = judge(&healthy());
    assert!(report.ok, "{report:#?}");
    assert_eq!(report.first_failed, None);
    let names: Vec<&str> = report.checks.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, CHECK_NAMES);
    assert!(report.checks.iter().all(|c| c.hint.is_empty()));
}

#[test]
fn a_silent_robot_fails_the_link_and_skips_the_rest_of_the_robot() {
    let mut m = healthy();
    m.robot = RobotLinkMeasurement::Go1(RobotMeasurement {
        sent: 1000,
        ..RobotMeasurement::default()
    });
    let report = judge(&m);
    assert_eq!(report.first_failed.as_deref(), Some("robot_link"));
    assert_eq!(failed(&m), ["robot_link"]);
    for name in ["robot_crc", "robot_rate", "robot_state", "robot_mode"] {
        let c = report.check(name).expect("listed");
        assert_eq!(c.status, CheckStatus::Skipped, "{c:?}");
        assert!(c.hint.contains("robot_link"), "{c:?}");
    }
    // States from elsewhere name --robot.
    go1(&mut m).foreign = 40;
    let c = judge(&m).check("robot_link").cloned().expect("listed");
    assert!(c.hint.contains("--robot"), "{c:?}");
}

#[test]
fn crc_errors_above_one_percent_fail_the_crc_check_only() {
    let mut m = healthy();
    go1(&mut m).crc_errors = 10;
    go1(&mut m).good = 990;
    assert!(judge(&m).ok, "1 % is within the limit");
    go1(&mut m).crc_errors = 50;
    go1(&mut m).good = 950;
    assert_eq!(failed(&m), ["robot_crc"]);
    let c = judge(&m).check("robot_crc").cloned().expect("listed");
    assert!(c.value.contains("encrypted"), "the good ones' form: {c:?}");
}

#[test]
fn the_rate_fails_below_400_hz_and_names_repeats() {
    let mut m = healthy();
    go1(&mut m).good = 799;
    go1(&mut m).repeated = 201;
    assert_eq!(failed(&m), ["robot_rate"]);
    let c = judge(&m).check("robot_rate").cloned().expect("listed");
    assert!(c.hint.contains("repeated"), "{c:?}");
    go1(&mut m).good = 800;
    assert!(judge(&m).ok);
}

#[test]
fn a_robot_deaf_to_the_stand_command_names_the_other_level_flag() {
    let mut m = healthy();
    go1(&mut m).mode = Some(7);
    assert_eq!(failed(&m), ["robot_mode"]);
    let c = judge(&m).check("robot_mode").cloned().expect("listed");
    assert!(c.hint.contains("--level-flag 0x00"), "{c:?}");
    go1(&mut m).level_flag = 0;
    let c = judge(&m).check("robot_mode").cloned().expect("listed");
    assert!(c.hint.contains("--level-flag 0xEE"), "{c:?}");
}

#[test]
fn a_low_battery_fails_the_state_but_an_unreported_one_does_not() {
    let mut m = healthy();
    go1(&mut m).battery_percent = Some(12);
    assert_eq!(failed(&m), ["robot_state"]);
    go1(&mut m).battery_percent = Some(0);
    assert!(judge(&m).ok);
}

#[test]
fn the_sensor_rate_holds_to_twenty_percent() {
    let mut m = healthy();
    m.sensor.lines_ok = 24; // 8 Hz: −20 %
    assert!(judge(&m).ok);
    m.sensor.lines_ok = 10; // a third of 10 Hz
    assert_eq!(failed(&m), ["sensor_rate"]);
    m.sensor.lines_ok = 37; // +23 %
    assert_eq!(failed(&m), ["sensor_rate"]);
    m.sensor.lines_ok = 0;
    let report = judge(&m);
    assert_eq!(failed(&m), ["sensor_rate"]);
    assert!(
        report
            .check("sensor_rate")
            .expect("listed")
            .hint
            .contains("stalled")
    );
    assert_eq!(
        report.check("sensor_parse").expect("listed").status,
        CheckStatus::Skipped
    );
}

#[test]
fn an_unopened_port_skips_every_sensor_check_but_the_calibration() {
    let mut m = healthy();
    m.sensor.port = Err("opening /dev/ttyACM0: no such file".into());
    let report = judge(&m);
    assert_eq!(failed(&m), ["sensor_port"]);
    assert_eq!(
        report.check("calibration").expect("listed").status,
        CheckStatus::Pass
    );
    for name in [
        "sensor_rate",
        "sensor_parse",
        "sensor_plausible",
        "sensor_bias",
        "vacuum",
    ] {
        assert_eq!(
            report.check(name).expect("listed").status,
            CheckStatus::Skipped,
            "{name}"
        );
    }
}

#[test]
fn malformed_lines_and_rejections_fail_their_own_checks() {
    let mut m = healthy();
    m.sensor.lines_ok = 29;
    m.sensor.lines_bad = 1;
    assert_eq!(failed(&m), ["sensor_parse"]);
    let mut m = healthy();
    m.sensor.rejected = 1;
    m.sensor.last_rejection = Some("range p3".into());
    assert_eq!(failed(&m), ["sensor_plausible"]);
    let mut m = healthy();
    m.sensor.halts = 1;
    assert_eq!(failed(&m), ["sensor_plausible"]);
}

#[test]
fn a_missing_calibration_fails_its_check_and_skips_the_bias() {
    let mut m = healthy();
    m.calibration = CalibrationMeasurement {
        source: "cal.json".into(),
        loaded: Err("reading calibration file cal.json: No such file".into()),
    };
    let report = judge(&m);
    assert_eq!(failed(&m), ["calibration"]);
    assert!(
        report
            .check("calibration")
            .expect("listed")
            .value
            .contains("cal.json")
    );
    assert_eq!(
        report.check("sensor_bias").expect("listed").status,
        CheckStatus::Skipped
    );
}

#[test]
fn a_swapped_chamber_fails_the_bias_and_names_both_chambers() {
    let mut m = healthy();
    // P1 and P4 swapped at p_v = 300 with the authors' constants.
    let cal = crate::mighty::Calibration::default();
    let d = (cal.a[3] - cal.a[0]) * 300.0 + (cal.b[3] - cal.b[0]);
    m.sensor.mean_residuals = Some([d, 0.0, 0.0, -d]);
    assert_eq!(failed(&m), ["sensor_bias"]);
    let c = judge(&m).check("sensor_bias").cloned().expect("listed");
    assert!(c.hint.contains("P1 and P4"), "{c:?}");
    // An even load (an object resting, an even pull) is no bias fault.
    m.sensor.mean_residuals = Some([-24.0, -24.5, -23.8, -24.2]);
    assert!(judge(&m).ok);
}

#[test]
fn the_vacuum_is_held_to_what_was_asked() {
    let mut m = healthy();
    m.sensor.vacuum_expected = VacuumExpectation::Absent;
    assert_eq!(failed(&m), ["vacuum"]);
    m.sensor.vacuum_expected = VacuumExpectation::Present;
    assert!(judge(&m).ok);
    m.sensor.vacuum_lost = Some(true);
    assert_eq!(failed(&m), ["vacuum"]);
}

#[test]
fn a_stalled_loop_fails_by_its_p99_or_its_worst_stall() {
    let mut m = healthy();
    m.host.lateness_p99_us = 2500.0;
    assert_eq!(failed(&m), ["loop"]);
    let mut m = healthy();
    m.host.period_max_us = 202_000.0; // a 200 ms stall
    assert_eq!(failed(&m), ["loop"]);
    m.host.fifo_priority = None;
    let c = judge(&m).check("loop").cloned().expect("listed");
    assert!(c.hint.contains("rtprio"), "{c:?}");
    let mut m = healthy();
    m.host.ticks = 0;
    assert_eq!(failed(&m), ["loop"]);
}

#[test]
fn the_report_round_trips_and_matches_its_schema() {
    let report = judge(&healthy());
    let json = serde_json::to_value(&report).expect("json");
    let schema = crate::protocol::reply_schema_for::<PreflightReport>();
    crate::protocol::conformance::check(&schema, &json).expect("conforms");
    let back: PreflightReport = serde_json::from_value(json).expect("reads back");
    assert_eq!(back, report);
}
