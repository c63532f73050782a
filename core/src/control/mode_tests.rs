use super::*;
use crate::control::estop::EstopSource;
use ControlMode::*;

const PRESS: EstopPress = EstopPress {
    seq: 7,
    source: EstopSource::Rest,
};

fn reset(estop: Option<u64>) -> ControlRequest {
    ControlRequest::Reset { estop }
}

#[test]
fn the_table() {
    use ControlRequest::{Estop, Start, Stop};
    let latest = Some(PRESS.seq);
    let ok = |from, req, to| {
        assert_eq!(transition(from, req, latest), Ok(to), "{from:?} {req:?}");
    };
    let no = |from, req, refusal| {
        assert_eq!(
            transition(from, req, latest).map_err(|e| e.refusal),
            Err(refusal),
            "{from:?} {req:?}"
        );
    };
    for from in ControlMode::ALL {
        ok(from, Estop(PRESS), Estopped);
    }
    ok(Idle, Start, Running);
    ok(Running, Start, Running);
    ok(Running, Stop, Idle);
    ok(Idle, Stop, Idle);
    ok(Estopped, Stop, Estopped);
    ok(Detached, Stop, Detached);
    ok(Idle, reset(None), Idle);
    ok(Detached, reset(None), Idle);
    ok(Detached, reset(latest), Idle);
    ok(Estopped, reset(latest), Idle);
    no(Estopped, reset(None), Refusal::ResetNamesNoEstop);
    no(Estopped, reset(Some(6)), Refusal::ResetNamesAnotherEstop);
    no(Estopped, reset(Some(8)), Refusal::ResetNamesAnotherEstop);
    no(Running, reset(latest), Refusal::ResetWhileRunning);
    no(Estopped, Start, Refusal::EstopLatched);
    no(Detached, Start, Refusal::DetachedLatched);
    // Manual drive: from idle only, left by stop or e-stop.
    let manual = ControlRequest::Manual;
    ok(Idle, manual, Manual);
    ok(Manual, manual, Manual);
    ok(Manual, Stop, Idle);
    ok(Manual, Estop(PRESS), Estopped);
    no(Running, manual, Refusal::ManualFromIdleOnly);
    no(Estopped, manual, Refusal::EstopLatched);
    no(Detached, manual, Refusal::DetachedLatched);
    no(Manual, Start, Refusal::ManualDriveOn);
    no(Manual, reset(None), Refusal::ResetWhileDriving);
    no(Manual, reset(latest), Refusal::ResetWhileDriving);
}

#[test]
fn manual_drive_and_the_admittance_law_never_meet() {
    // No request leads from running to manual or from manual to running.
    let requests = [
        ControlRequest::Start,
        ControlRequest::Stop,
        ControlRequest::Manual,
        ControlRequest::Estop(PRESS),
        reset(None),
        reset(Some(PRESS.seq)),
    ];
    for req in requests {
        assert_ne!(
            transition(Running, req, Some(PRESS.seq)),
            Ok(Manual),
            "{req:?}"
        );
        assert_ne!(
            transition(Manual, req, Some(PRESS.seq)),
            Ok(Running),
            "{req:?}"
        );
    }
    // Only the manual request leads to manual, and only from idle or manual.
    for from in ControlMode::ALL {
        for req in requests {
            if transition(from, req, Some(PRESS.seq)) == Ok(Manual) {
                assert!(
                    req == ControlRequest::Manual && matches!(from, Idle | Manual),
                    "{from:?} {req:?}"
                );
            }
        }
    }
}

#[test]
fn only_start_leads_to_running() {
    let requests = [
        ControlRequest::Stop,
        ControlRequest::Estop(PRESS),
        ControlRequest::Manual,
        reset(None),
        reset(Some(PRESS.seq)),
    ];
    for from in ControlMode::ALL {
        for req in requests {
            assert_ne!(transition(from, req, Some(PRESS.seq)), Ok(Running));
        }
    }
}

#[test]
fn refusal_codes_round_trip() {
    for r in Refusal::ALL {
        assert_eq!(Refusal::from_code(r.code()), Some(r));
    }
    assert_eq!(Refusal::from_code(200), None);
}

#[test]
fn names() {
    assert_eq!(
        serde_json::to_string(&Estopped).expect("ser"),
        "\"estopped\""
    );
    for m in ControlMode::ALL {
        assert_eq!(
            serde_json::to_string(&m).expect("ser"),
            format!("\"{}\"", m.as_str())
        );
    }
    assert!(Estopped.is_latched() && Detached.is_latched());
    assert!(!Idle.is_latched() && !Running.is_latched() && !Manual.is_latched());
    let refused = transition(Estopped, reset(None), Some(1)).expect_err("refused");
    assert!(
        refused
            .to_string()
            .starts_with("cannot reset while estopped: ")
    );
}
