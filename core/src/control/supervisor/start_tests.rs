//! The start guard inside the supervisor: a start into a preload is
//! refused on the loop's own tick, and changes nothing.

use super::*;
use crate::control::Refusal;

const DT: f64 = 0.002;

fn pulled(u_h: [f64; 3]) -> SupervisorInput {
    SupervisorInput {
        u_h,
        f: [-3.0; 4],
        dt_s: DT,
        ..SupervisorInput::default()
    }
}

fn guarded() -> Supervisor {
    let config = SupervisorConfig {
        start_guard: Some(StartGuard::default()),
        ..SupervisorConfig::default()
    };
    Supervisor::new(Params::default(), config).expect("valid")
}

#[test]
fn a_start_into_a_preload_is_refused_and_the_robot_stays_still() {
    let mut s = guarded();
    // The person takes up 150 N while the robot stands.
    for _ in 0..100 {
        let out = s.tick(&pulled([150.0, 0.0, 0.0]));
        assert_eq!(out.command.velocity_body, [0.0; 3]);
    }
    let refused = s.request(ControlRequest::Start).expect_err("preloaded");
    assert_eq!(refused.refusal, Refusal::Preloaded);
    assert_eq!(s.mode(), ControlMode::Idle);
    let out = s.tick(&pulled([150.0, 0.0, 0.0]));
    assert_eq!(out.command.velocity_body, [0.0; 3], "nothing started");
    // A turn alone past its bound refuses too.
    s.tick(&pulled([0.0, 0.0, 4.0]));
    assert_eq!(
        s.request(ControlRequest::Start).map_err(|e| e.refusal),
        Err(Refusal::Preloaded)
    );
    // Let go below the guard: the start takes and the law answers the
    // small pull, no faster than a key press of the manual drive.
    s.tick(&pulled([8.0, 0.0, 0.5]));
    assert_eq!(s.request(ControlRequest::Start), Ok(ControlMode::Running));
    let out = s.tick(&pulled([8.0, 0.0, 0.5]));
    let drive = s.config().drive;
    assert!(out.command.velocity_body[0] > 0.0);
    assert!(out.command.velocity_body[0] <= drive.accel_xy * DT + 1e-12);
}

#[test]
fn without_a_guard_every_start_takes_as_trial_files_before_it_did() {
    let mut s = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    s.tick(&pulled([150.0, 0.0, 0.0]));
    assert_eq!(s.request(ControlRequest::Start), Ok(ControlMode::Running));
    // A snapshot carries the held wrench, so a resumed supervisor judges
    // a start as the live one did.
    let mut live = guarded();
    live.tick(&pulled([150.0, 0.0, 0.0]));
    let config = *live.config();
    let mut resumed =
        Supervisor::resume(Params::default(), config, &live.snapshot()).expect("resume");
    assert_eq!(
        resumed
            .request(ControlRequest::Start)
            .map_err(|e| e.refusal),
        Err(Refusal::Preloaded)
    );
}
