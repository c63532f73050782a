use tandem_core::barrier::lag_fit::{LagCurvePoint, LagFit, LagSegment};
use tandem_core::protocol::recordings::BapPatch;

use super::*;

fn lag_reply(tau_safe: f64) -> LagFitReply {
    let fit = LagFit {
        tau_hat_s: tau_safe - 0.001,
        spread_s: 0.002,
        standard_error_s: 0.0005,
        tau_safe_s: tau_safe,
        gain: 1.0,
        r_squared: 0.99,
        windows: 90,
        reversals: 8,
        duration_s: 9.0,
        segments: vec![LagSegment {
            start_s: 0.0,
            end_s: 1.0,
            tau_s: tau_safe,
        }],
        curve: vec![
            LagCurvePoint {
                t_s: 0.1,
                commanded: 0.2,
                measured: 0.1,
                fitted: 0.11,
            },
            LagCurvePoint {
                t_s: 0.2,
                commanded: 0.4,
                measured: 0.3,
                fitted: 0.29,
            },
        ],
    };
    LagFitReply::of("lag-drive".into(), 4500, &fit)
}

fn cup_reply(applied: Option<Params>) -> BapFitReply {
    BapFitReply {
        trial: "cup".into(),
        samples: 400,
        ticks: 20_000,
        r_squared: 0.98,
        estimate: [1500.0, 60.0],
        standard_errors: [10.0, 2.0],
        patch: BapPatch {
            s_hat: 1520.0,
            b_hat: 56.0,
            tau_hat: 0.152,
        },
        applied,
    }
}

#[test]
fn the_steps_follow_the_fits_and_apply_only_what_was_shown() {
    let mut c = Calibration::default();
    assert_eq!(c.step(), Step::LagDrive);
    assert_eq!(c.fit_lag(), None, "no trial named");
    c.lag_trial = " lag-drive ".into();
    assert_eq!(c.fit_lag().map(|r| r.trial), Some("lag-drive".into()));
    c.cup_trial = "cup".into();
    assert_eq!(c.fit_cup(false), None, "no lag yet: no cup fit");
    assert_eq!(c.apply(), None);
    c.lag_fitted(lag_reply(0.152));
    assert_eq!(c.step(), Step::CupTrial);
    let req = c.fit_cup(false).expect("a cup fit");
    assert_eq!(req.tau_hat.map(f64::to_bits), Some(0.152f64.to_bits()));
    assert!(!req.apply);
    assert_eq!(c.apply(), None, "nothing shown yet: nothing to apply");
    c.cup_fitted(cup_reply(None));
    assert_eq!(c.step(), Step::Apply);
    let apply = c.apply().expect("apply");
    assert!(apply.apply && apply.trial == "cup");
    assert_eq!(apply.tau_hat, req.tau_hat);
    assert!(!c.applied_as_shown());
    // The loop's set after the apply.
    let p = Params {
        s_hat: 1520.0,
        b_hat: 56.0,
        tau_hat: 0.152,
        ..Params::default()
    };
    c.cup_fitted(cup_reply(Some(p)));
    assert_eq!(c.step(), Step::Done);
    assert!(c.applied_as_shown());
    let off = Params { b_hat: 57.0, ..p };
    c.cup_fitted(cup_reply(Some(off)));
    assert!(
        !c.applied_as_shown(),
        "a set that is not the fit's is flagged"
    );
    // A new lag fit voids the cup fit made at the old τ̂.
    c.lag_fitted(lag_reply(0.2));
    assert_eq!((c.step(), c.cup.is_none()), (Step::CupTrial, true));
}

#[test]
fn a_refusal_is_shown_and_the_fits_stand() {
    let mut c = Calibration {
        lag_trial: "x".into(),
        ..Calibration::default()
    };
    c.refused("the command reversed 0 times".into());
    assert_eq!(c.step(), Step::LagDrive);
    assert!(c.refusal.as_deref().is_some_and(|r| r.contains("reversed")));
    c.lag_fitted(lag_reply(0.15));
    assert_eq!(c.refusal, None);
    let (measured, fitted) = c.lag_curves();
    assert_eq!(measured, vec![[0.1, 0.1], [0.2, 0.3]]);
    assert_eq!(fitted.len(), 2);
}
