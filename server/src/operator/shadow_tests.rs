//! Shadow mode through the operator layer against the real control loop
//! around a probe backend: one whose links, standing and pull the test
//! sets, and which counts every command it is sent that would move a
//! robot. So each rule of leaving shadow is seen refusing, and the send
//! point is seen holding, whatever the controller computes.

// A command is zero or it is not: exact comparisons on purpose.
#![allow(clippy::float_cmp)]

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use tandem_core::control::{
    ControlMode, DriveMode, EstopSource, LinkStatus, Refusal, RobotCommand, Role,
};
use tandem_core::params::{BapMode, DampingMode, ParamsPatch};
use tandem_core::telemetry::TelemetryRecord;

use super::{Operator, OperatorError};
use crate::backend::{
    Backend, BackendHandles, BackendKind, EmergencyStop, SensorReading, TickTime,
};
use crate::{Server, ServerConfig};

/// What the test sets and what the probe saw.
#[derive(Debug, Default)]
struct World {
    sensor_link: AtomicU8,
    robot_link: AtomicU8,
    not_standing: AtomicBool,
    /// The person pulls forward and twists (else the object is at rest).
    pulling: AtomicBool,
    sent: AtomicU64,
    /// Commands that would move a robot: walk, or any velocity.
    moving: AtomicU64,
}

fn link(code: u8) -> LinkStatus {
    match code {
        0 => LinkStatus::Ok,
        1 => LinkStatus::Stale,
        _ => LinkStatus::Down,
    }
}

fn code(l: LinkStatus) -> u8 {
    match l {
        LinkStatus::Ok => 0,
        LinkStatus::Stale => 1,
        LinkStatus::Down => 2,
    }
}

struct Probe(Arc<World>);

struct NoStop;

impl EmergencyStop for NoStop {
    fn command_zero(&self) {}
}

impl Backend for Probe {
    fn kind(&self) -> BackendKind {
        BackendKind::Go1
    }

    fn read(&mut self, _time: &TickTime) -> SensorReading {
        let w = &self.0;
        // Under the start guard (13 N), as a start needs.
        let pull = w.pulling.load(Ordering::Relaxed);
        SensorReading {
            u_h: if pull { [10.0, 2.0, 0.1] } else { [0.0; 3] },
            f: [-3.0; 4],
            fresh: true,
            sensor_link: link(w.sensor_link.load(Ordering::Relaxed)),
            robot_link: link(w.robot_link.load(Ordering::Relaxed)),
            robot_standing: !w.not_standing.load(Ordering::Relaxed),
            ..SensorReading::default()
        }
    }

    fn command(&mut self, command: &RobotCommand) {
        self.0.sent.fetch_add(1, Ordering::Relaxed);
        if command.drive == DriveMode::Walk || command.velocity_body != [0.0; 3] {
            self.0.moving.fetch_add(1, Ordering::Relaxed);
        }
    }

    fn reset(&mut self) {}

    fn emergency_stop(&self) -> Arc<dyn EmergencyStop> {
        Arc::new(NoStop)
    }
}

fn server(shadow: bool) -> (Server, Arc<World>) {
    let mut c = ServerConfig::default();
    c.control.realtime_priority = 0;
    c.control.lock_memory = false;
    c.recordings_dir = None;
    c.go1.shadow = shadow;
    let world = Arc::new(World::default());
    let server = Server::start_with(
        Probe(world.clone()),
        BackendHandles::default(),
        &c,
        "shadow-tests".to_owned(),
    )
    .expect("start");
    (server, world)
}

/// The latest record once `what` holds of it (5 s at most).
async fn until(op: &Operator, what: impl Fn(&TelemetryRecord) -> bool) -> TelemetryRecord {
    let start = Instant::now();
    loop {
        if let Some(r) = op.board().latest().filter(|r| what(r)) {
            return r;
        }
        assert!(start.elapsed() < Duration::from_secs(5), "never came");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

fn refused_by(result: &Result<impl std::fmt::Debug, OperatorError>, refusal: Refusal) {
    match result {
        Err(OperatorError::Conflict { rule, .. }) if rule == refusal.rule() => {}
        other => panic!("expected {refusal:?}, got {other:?}"),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn in_shadow_the_robot_is_sent_only_stand_whatever_the_controller_computes() {
    let (server, world) = server(true);
    let op = server.operator();
    world.pulling.store(true, Ordering::Relaxed);
    until(&op, |r| r.shadow && r.seq > 10).await;
    op.start(Role::Operator, None)
        .await
        .expect("a start in shadow");
    // Every barrier and damping mode, BAP on and off, stiffer and softer.
    for patch in [
        ParamsPatch {
            bap: Some(false),
            damping_mode: Some(DampingMode::High),
            ..ParamsPatch::default()
        },
        ParamsPatch {
            bap: Some(true),
            bap_mode: Some(BapMode::Predictive),
            damping_mode: Some(DampingMode::Low),
            ..ParamsPatch::default()
        },
        ParamsPatch {
            bap_mode: Some(BapMode::Adaptive),
            damping_mode: Some(DampingMode::Variable),
            damping_xy: Some(10.0),
            ..ParamsPatch::default()
        },
    ] {
        op.patch_params(&patch).await.expect("patch");
        tokio::time::sleep(Duration::from_millis(60)).await;
    }
    let r = until(&op, |r| r.control == ControlMode::Running && r.v[0] > 0.05).await;
    assert!(r.shadow, "the record says shadow");
    // Long enough for the would-be velocity to build up.
    tokio::time::sleep(Duration::from_millis(300)).await;
    // The would-be stop ramp is not sent either.
    op.stop(Role::Operator).await.expect("stop");
    // A start, an e-stop and its reset: the robot still gets only stand.
    op.start(Role::Operator, None).await.expect("restart");
    let press = op.estop(EstopSource::Dashboard).await.expect("estop");
    op.reset(Role::Operator, press.estop.map(|p| p.seq))
        .await
        .expect("reset");
    let sent = world.sent.load(Ordering::Relaxed);
    assert!(sent > 200, "{sent} ticks sent");
    assert_eq!(
        world.moving.load(Ordering::Relaxed),
        0,
        "a motion command in shadow"
    );
    assert!(
        op.in_shadow(),
        "start, stop, e-stop and reset leave shadow as it was"
    );
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn leaving_shadow_is_refused_on_every_rule_and_changes_nothing() {
    let (server, world) = server(true);
    let op = server.operator();
    until(&op, |r| r.shadow && r.seq > 10).await;
    let leave = || op.set_shadow(Role::Operator, false);
    for (sensor, robot) in [
        (LinkStatus::Stale, LinkStatus::Ok),
        (LinkStatus::Down, LinkStatus::Ok),
        (LinkStatus::Ok, LinkStatus::Stale),
        (LinkStatus::Ok, LinkStatus::Down),
    ] {
        world.sensor_link.store(code(sensor), Ordering::Relaxed);
        world.robot_link.store(code(robot), Ordering::Relaxed);
        until(&op, |r| r.sensor_link == sensor && r.robot_link == robot).await;
        let refused = leave().await;
        refused_by(&refused, Refusal::ShadowLinkNotOk);
        let Err(OperatorError::Conflict { message, .. }) = &refused else {
            unreachable!()
        };
        assert!(message.contains("links.robot is"), "{message}");
    }
    world.sensor_link.store(0, Ordering::Relaxed);
    world.robot_link.store(0, Ordering::Relaxed);
    world.not_standing.store(true, Ordering::Relaxed);
    until(&op, |r| {
        r.sensor_link == LinkStatus::Ok && r.robot_link == LinkStatus::Ok
    })
    .await;
    refused_by(&leave().await, Refusal::ShadowRobotNotStanding);
    world.not_standing.store(false, Ordering::Relaxed);
    // While the controller commands motion (running here).
    world.pulling.store(true, Ordering::Relaxed);
    until(&op, |r| r.seq > 0).await;
    op.start(Role::Operator, None)
        .await
        .expect("start in shadow");
    refused_by(&leave().await, Refusal::ShadowWhileMoving);
    refused_by(&op.manual(Role::Operator).await, Refusal::ManualInShadow);
    op.stop(Role::Operator).await.expect("stop");
    world.pulling.store(false, Ordering::Relaxed);
    until(&op, |r| r.control == ControlMode::Idle && r.v == [0.0; 3]).await;
    // Manual drive is refused in shadow, by its own rule.
    refused_by(&op.manual(Role::Operator).await, Refusal::ManualInShadow);
    // A script may not take the robot out of shadow.
    assert!(matches!(
        op.set_shadow(Role::Automation, false).await,
        Err(OperatorError::Denied { .. })
    ));
    assert!(op.in_shadow(), "every refusal left shadow on");
    assert_eq!(world.moving.load(Ordering::Relaxed), 0);
    // All rules met: live, and a start then walks the robot.
    let live = leave().await.expect("leave shadow");
    assert!(!live.shadow);
    world.pulling.store(true, Ordering::Relaxed);
    until(&op, |r| !r.shadow && r.seq > 0).await;
    // A live start on the robot also needs a pre-flight and a sign
    // check that passed.
    let passed = || tandem_core::protocol::preflight::PreflightReport::of(Vec::new());
    let _ = op.file_preflight(passed());
    op.parts.preflight.record_sign_check(passed());
    op.start(Role::Operator, None).await.expect("start live");
    until(&op, |r| r.control == ControlMode::Running && r.v[0] > 0.01).await;
    tokio::time::sleep(Duration::from_millis(50)).await;
    assert!(world.moving.load(Ordering::Relaxed) > 0, "live walks");
    // Entering shadow in motion is refused as well; a script may enter.
    refused_by(
        &op.set_shadow(Role::Automation, true).await,
        Refusal::ShadowWhileMoving,
    );
    op.stop(Role::Operator).await.expect("stop");
    world.pulling.store(false, Ordering::Relaxed);
    until(&op, |r| r.control == ControlMode::Idle && r.v == [0.0; 3]).await;
    let back = op.set_shadow(Role::Automation, true).await.expect("enter");
    assert!(back.shadow);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_fault_drops_to_stopped_and_a_reconnect_leaves_shadow_on() {
    let (server, world) = server(true);
    let op = server.operator();
    world.pulling.store(true, Ordering::Relaxed);
    until(&op, |r| r.shadow && r.seq > 10).await;
    op.start(Role::Operator, None)
        .await
        .expect("start in shadow");
    until(&op, |r| r.control == ControlMode::Running).await;
    // The robot link drops: the loop halts to idle, shadow stays on.
    world
        .robot_link
        .store(code(LinkStatus::Down), Ordering::Relaxed);
    let halted = until(&op, |r| r.robot_link == LinkStatus::Down).await;
    assert_eq!(halted.control, ControlMode::Idle);
    assert!(halted.shadow);
    // ... and it comes back: still shadow, and nothing moved.
    world
        .robot_link
        .store(code(LinkStatus::Ok), Ordering::Relaxed);
    let back = until(&op, |r| r.robot_link == LinkStatus::Ok).await;
    assert!(back.shadow, "a reconnect never leaves shadow");
    tokio::time::sleep(Duration::from_millis(50)).await;
    assert!(op.in_shadow());
    assert_eq!(world.moving.load(Ordering::Relaxed), 0);
    server.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_starts_live_unless_told_and_a_shadow_body_is_read_strictly() {
    let (server, _world) = server(false);
    let op = server.operator();
    let r = until(&op, |r| r.seq > 10).await;
    assert!(!r.shadow && !op.in_shadow());
    for bad in [
        &b"{}"[..],
        b"{\"shadow\": 1}",
        b"{\"shadow\": true, \"x\": 1}",
        b"",
    ] {
        let e = super::body::shadow(bad).expect_err("refused");
        assert!(matches!(e, OperatorError::Malformed { .. }), "{e:?}");
    }
    assert!(super::body::shadow(b"{\"shadow\": true}").expect("reads"));
    server.stop().await;
}
