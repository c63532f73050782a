//! The barrier's guided calibration (docs/hardware.md, "Calibrating the
//! barrier"): which step the operator is at, the two fits the server
//! answered, and the one request that applies them. Step 1 drives the
//! robot back and forth without the object (the Drive panel, keys Q/E
//! with the deadman) and fits τ̂ from that trial; step 2 plays the guided
//! cup trial with the person holding still (the Drive panel's calibration
//! trial) and fits ŝ, b̂ at that τ̂; Apply asks the server to fit the cup
//! trial again at the same τ̂ and apply its patch through the parameters'
//! envelopes, so what is applied is what was shown, and a refused fit
//! applies nothing.

use tandem_core::params::Params;
use tandem_core::protocol::calibration::{LagFitReply, LagFitRequest};
use tandem_core::protocol::recordings::{BapFitReply, BapFitRequest};

/// Where the operator is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step {
    /// Drive the lag trial and name it.
    LagDrive,
    /// Record the cup trial and name it.
    CupTrial,
    /// Both fits are in: apply them.
    Apply,
    /// Applied, and the loop's set carries the fit's values.
    Done,
}

/// The calibration's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Calibration {
    /// The lag drive's trial name.
    pub lag_trial: String,
    /// The cup trial's name.
    pub cup_trial: String,
    /// The lag fit the server answered.
    pub lag: Option<LagFitReply>,
    /// The cup fit, at the lag fit's τ̂.
    pub cup: Option<BapFitReply>,
    /// The set the loop applied, once applied.
    pub applied: Option<Params>,
    /// The last refusal, in the server's words.
    pub refusal: Option<String>,
}

impl Calibration {
    /// The step the operator is at.
    #[must_use]
    pub fn step(&self) -> Step {
        match (&self.lag, &self.cup, &self.applied) {
            (None, _, _) => Step::LagDrive,
            (Some(_), None, _) => Step::CupTrial,
            (Some(_), Some(_), None) => Step::Apply,
            (Some(_), Some(_), Some(_)) => Step::Done,
        }
    }

    /// The lag fit's request, once a trial is named.
    #[must_use]
    pub fn fit_lag(&self) -> Option<LagFitRequest> {
        let trial = self.lag_trial.trim();
        (!trial.is_empty()).then(|| LagFitRequest {
            trial: trial.to_owned(),
            apply: false,
        })
    }

    /// The cup fit's request at the lag fit's τ̂ (its safe side), once both
    /// are there; `apply` makes it the one action that applies.
    #[must_use]
    pub fn fit_cup(&self, apply: bool) -> Option<BapFitRequest> {
        let tau = self.lag.as_ref()?.patch.tau_hat;
        let trial = self.cup_trial.trim();
        (!trial.is_empty()).then(|| BapFitRequest {
            trial: trial.to_owned(),
            tau_hat: Some(tau),
            apply,
        })
    }

    /// The Apply action's request: only with both fits shown.
    #[must_use]
    pub fn apply(&self) -> Option<BapFitRequest> {
        self.cup.as_ref()?;
        self.fit_cup(true)
    }

    /// The lag fit came: the cup fit before it no longer holds.
    pub fn lag_fitted(&mut self, reply: LagFitReply) {
        self.lag = Some(reply);
        self.cup = None;
        self.applied = None;
        self.refusal = None;
    }

    /// A cup fit came; with `applied`, the set the loop took.
    pub fn cup_fitted(&mut self, reply: BapFitReply) {
        self.applied = reply.applied;
        self.cup = Some(reply);
        self.refusal = None;
    }

    /// A fit was refused: nothing was applied.
    pub fn refused(&mut self, why: String) {
        self.refusal = Some(why);
    }

    /// Whether the applied set carries exactly the shown fit's values.
    #[must_use]
    pub fn applied_as_shown(&self) -> bool {
        match (&self.cup, &self.applied) {
            (Some(cup), Some(p)) => {
                p.s_hat.to_bits() == cup.patch.s_hat.to_bits()
                    && p.b_hat.to_bits() == cup.patch.b_hat.to_bits()
                    && p.tau_hat.to_bits() == cup.patch.tau_hat.to_bits()
            }
            _ => false,
        }
    }

    /// The lag fit's curves as plot points: (measured, fitted), rad/s
    /// against s.
    #[must_use]
    pub fn lag_curves(&self) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        let Some(lag) = &self.lag else {
            return (Vec::new(), Vec::new());
        };
        let c = &lag.curve;
        let pts = |ys: &[f64]| c.t_s.iter().zip(ys).map(|(t, y)| [*t, *y]).collect();
        (pts(&c.measured), pts(&c.fitted))
    }
}

#[cfg(test)]
#[path = "calibration_tests.rs"]
mod tests;
