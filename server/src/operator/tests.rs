//! The layer from a door's side: typed requests against a running loop
//! on the sim backend, each refusal changing nothing.

use tandem_core::control::{ControlMode, EstopSource, Role};
use tandem_core::params::ParamsPatch;
use tandem_core::protocol::trial::TrialLabels;

use super::OperatorError;
use crate::{Server, ServerConfig};

fn server() -> Server {
    let mut c = ServerConfig::default();
    c.control.realtime_priority = 0;
    c.control.lock_memory = false;
    c.recordings_dir = None;
    Server::start(&c, "operator-tests".to_owned()).expect("start")
}

fn labels(subject: &str, notes: &str) -> TrialLabels {
    TrialLabels {
        subject: subject.to_owned(),
        notes: notes.to_owned(),
        ..TrialLabels::default()
    }
}

#[tokio::test]
async fn a_refused_start_changes_nothing_and_names_the_rule() {
    let server = server();
    let op = server.operator();
    let first = op.set_labels(labels("S01", "")).expect("labels");
    let bad = op.start(Role::Operator, Some(labels("S02", "\u{7}"))).await;
    assert!(
        matches!(&bad, Err(OperatorError::Invalid { field, .. }) if field == "notes"),
        "{bad:?}"
    );
    assert_eq!(op.labels(), first, "labels kept");
    let reply = op.start(Role::Operator, None).await.expect("start");
    assert_eq!(reply.control, ControlMode::Running);
    // A start while e-stopped is the transition table's to refuse, by
    // its rule.
    op.estop(EstopSource::Dashboard).await.expect("estop");
    let again = op.start(Role::Operator, Some(labels("S03", ""))).await;
    let Err(OperatorError::Conflict { message, rule }) = again else {
        panic!("{again:?}");
    };
    assert!(message.contains("cannot start while estopped"), "{message}");
    assert!(!rule.is_empty());
    assert_eq!(op.labels(), first, "the refused start put the labels back");
    server.stop().await;
}

#[tokio::test]
async fn an_estop_is_cleared_only_by_naming_it_with_a_persons_authority() {
    let server = server();
    let op = server.operator();
    op.start(Role::Operator, None).await.expect("start");
    let pressed = op.estop(EstopSource::Dashboard).await.expect("estop");
    let press = pressed.estop.expect("press");
    assert_eq!(pressed.control, ControlMode::Estopped);
    assert!(matches!(
        op.reset(Role::Operator, Some(0)).await,
        Err(OperatorError::Invalid { field, .. }) if field == "estop"
    ));
    assert!(matches!(
        op.reset(Role::Operator, None).await,
        Err(OperatorError::Conflict { .. })
    ));
    assert!(matches!(
        op.reset(Role::Automation, Some(press.seq)).await,
        Err(OperatorError::Denied { .. })
    ));
    assert!(matches!(
        op.start(Role::Operator, None).await,
        Err(OperatorError::Conflict { .. })
    ));
    let reset = op
        .reset(Role::Operator, Some(press.seq))
        .await
        .expect("reset");
    assert_eq!(reset.control, ControlMode::Idle);
    server.stop().await;
}

#[tokio::test]
async fn a_patch_applies_whole_or_not_at_all() {
    let server = server();
    let op = server.operator();
    let before = op.params();
    let broken = ParamsPatch {
        k1: Some(20.0),
        zeta_low: Some(f64::NAN),
        ..ParamsPatch::default()
    };
    assert!(matches!(
        op.patch_params(&broken).await,
        Err(OperatorError::Invalid { field, .. }) if field == "zeta_low"
    ));
    assert_eq!(op.params(), before, "nothing applied");
    let good = ParamsPatch {
        k1: Some(20.0),
        ..ParamsPatch::default()
    };
    let applied = op.patch_params(&good).await.expect("patch");
    assert!((applied.k1 - 20.0).abs() < 1e-12);
    assert_eq!(op.params(), applied);
    server.stop().await;
}

#[tokio::test]
async fn a_script_may_not_take_the_deadman_nor_arm_itself() {
    let server = server();
    let op = server.operator();
    assert!(matches!(
        op.manual(Role::Automation).await,
        Err(OperatorError::Denied { .. })
    ));
    assert!(matches!(
        op.arm_automation(Role::Automation),
        Err(OperatorError::Denied { .. })
    ));
    assert!(!op.automation().armed);
    let holder = op.take_drive().expect("free");
    assert!(op.take_drive().is_err(), "one console at a time");
    assert_eq!(op.drive_report().refused_connections, 1);
    drop(holder);
    assert!(op.take_drive().is_ok(), "free again once dropped");
    server.stop().await;
}
