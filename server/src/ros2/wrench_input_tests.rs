// Exact: the values pass through unchanged, no arithmetic.
#![allow(clippy::float_cmp)]

use super::*;
use tandem_core::mighty::plausibility::Verdict;
use tandem_core::ros2::msgs::{Header, Vector3, Wrench};

fn config() -> WrenchInputConfig {
    WrenchInputConfig {
        topic: "/ft_sensor/wrench".into(),
        namespace: "/tandem".into(),
        frame_id: "base_link".into(),
        plausibility: PlausibilityConfig::default(),
    }
}

fn msg(sec: i32, fx: f64, frame: &str) -> WrenchStamped {
    WrenchStamped {
        header: Header {
            stamp: Time { sec, nanosec: 0 },
            frame_id: frame.into(),
        },
        wrench: Wrench {
            force: Vector3 {
                x: fx,
                y: -1.0,
                z: 9.0,
            },
            torque: Vector3 {
                x: 0.5,
                y: 0.5,
                z: 0.2,
            },
        },
    }
}

#[test]
fn the_sensor_flag_names_a_topic_or_a_port() {
    assert_eq!(sensor_topic("ros2:/ft/wrench"), Some("/ft/wrench"));
    assert_eq!(sensor_topic("/dev/ttyACM0"), None);
}

#[test]
fn the_judge_takes_u_h_in_the_body_frame_through_the_gate() {
    let mut j = WrenchJudge::new(&config()).expect("limits");
    let t0 = Instant::now();
    let Taken::Published(s) = j.step(&msg(1, 2.0, "base_link"), t0) else {
        panic!("published");
    };
    // f_x, f_y, τ_z; force.z and the other torques are not u_h.
    assert_eq!(s.u_h, [2.0, -1.0, 0.2]);
    assert_eq!((s.seq, s.received_at), (1, t0));
    assert_eq!(s.verdict, Verdict::Accepted);
    assert_eq!(s.chamber_forces_n, [0.0; 4]);
    // A 40 N spike: published with the gate's refusal, so the loop holds zero.
    let Taken::Published(s) = j.step(&msg(2, 42.0, "base_link"), t0) else {
        panic!("published");
    };
    assert!(!s.verdict.is_accepted(), "{:?}", s.verdict);
    assert_eq!(s.seq, 2);
}

#[test]
fn another_frame_and_an_old_stamp_are_dropped() {
    let mut j = WrenchJudge::new(&config()).expect("limits");
    let now = Instant::now();
    assert_eq!(j.step(&msg(5, 1.0, "ft_sensor"), now), Taken::WrongFrame);
    assert!(matches!(
        j.step(&msg(5, 1.0, "base_link"), now),
        Taken::Published(_)
    ));
    assert_eq!(j.step(&msg(5, 1.0, "base_link"), now), Taken::OutOfOrder);
    assert_eq!(j.step(&msg(4, 1.0, "base_link"), now), Taken::OutOfOrder);
    assert!(matches!(
        j.step(&msg(6, 1.0, "base_link"), now),
        Taken::Published(_)
    ));
}

#[test]
fn handled_messages_fill_the_cell_and_the_counters() {
    let mut j = WrenchJudge::new(&config()).expect("limits");
    let (publisher, samples) = latest_sample();
    let counters = Arc::new(Counters::default());
    let board = GateBoard::new(PlausibilityConfig::default());
    assert!(samples.latest().is_none());
    handle(
        &mut j,
        &msg(1, 1.0, "base_link"),
        &publisher,
        &counters,
        &board,
    );
    handle(
        &mut j,
        &msg(1, 1.0, "base_link"),
        &publisher,
        &counters,
        &board,
    );
    handle(&mut j, &msg(2, 1.0, "odom"), &publisher, &counters, &board);
    handle(
        &mut j,
        &msg(3, f64::NAN, "base_link"),
        &publisher,
        &counters,
        &board,
    );
    let health = WrenchHealthReader { counters }.health();
    assert_eq!(
        (
            health.received,
            health.published,
            health.rejected,
            health.wrong_frame,
            health.out_of_order
        ),
        (4, 2, 1, 1, 1)
    );
    let latest = samples.latest().expect("a sample");
    assert_eq!(latest.seq, 2);
    assert!(!latest.verdict.is_accepted(), "the NaN sample, refused");
    assert_eq!(board.report().rejected, 1);
}
