//! The bodies of `POST /api/calibration/lag`: the robot's lag τ̂ measured
//! from a recorded back-and-forth drive (`tandem calibrate lag` reads the
//! same trial the same way), with its spread, R² and the fitted-versus-
//! measured curve; applied, when asked, as an ordinary parameter patch.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::barrier::lag_fit::LagFit;
use crate::params::Params;

/// The body of `POST /api/calibration/lag`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LagFitRequest {
    /// The trial's name (`GET /api/recordings`): its `NAME.mcap` is read
    /// (the commanded yaw rate and the heading the robot reported).
    pub trial: String,
    /// Apply the fit's patch through `PATCH /api/params`'s rules once it
    /// is made; a refused fit applies nothing.
    #[serde(default)]
    pub apply: bool,
}

/// One half-cycle of the drive fitted alone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LagSegmentReply {
    /// Its start in the trial (s).
    pub start_s: f64,
    /// Its end (s).
    pub end_s: f64,
    /// Its τ (s).
    pub tau_s: f64,
}

/// The fitted-versus-measured curve, window by window (0.1 s), columns of
/// equal length.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LagCurve {
    /// Each window's end in the trial (s).
    pub t_s: Vec<f64>,
    /// The mean yaw rate commanded (rad/s).
    pub commanded: Vec<f64>,
    /// The robot's yaw rate from the heading it reported (rad/s).
    pub measured: Vec<f64>,
    /// The lag model's at τ̂, times the fitted gain (rad/s).
    pub fitted: Vec<f64>,
}

/// `{"tau_hat"}` for `PATCH /api/params`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LagPatch {
    /// τ̂ (s): the estimate moved to its safe side (`tau_safe_s`).
    pub tau_hat: f64,
}

/// The reply of `POST /api/calibration/lag`: a fit every rule takes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct LagFitReply {
    /// The trial fitted.
    pub trial: String,
    /// Ticks read.
    pub ticks: usize,
    /// τ̂ estimated (s).
    pub tau_hat_s: f64,
    /// The standard deviation of the half-cycles' estimates (s).
    pub spread_s: f64,
    /// The standard error of τ̂ (s): spread / √(half-cycles).
    pub standard_error_s: f64,
    /// The value the patch applies: τ̂ + 2 standard errors (s), the safe
    /// side (docs/controller.md).
    pub tau_safe_s: f64,
    /// The robot's yaw-rate tracking gain.
    pub gain: f64,
    /// R² of the heading increments.
    pub r_squared: f64,
    /// Reversals of the command.
    pub reversals: usize,
    /// The drive's length (s).
    pub duration_s: f64,
    /// The half-cycles' own estimates.
    pub segments: Vec<LagSegmentReply>,
    /// Measured and fitted, window by window.
    pub curve: LagCurve,
    /// What `PATCH /api/params` takes.
    pub patch: LagPatch,
    /// With `apply`: the set the loop applied; otherwise `null`.
    pub applied: Option<Params>,
}

impl LagFitReply {
    /// The reply of `fit` of `trial` (`ticks` read), not applied.
    #[must_use]
    pub fn of(trial: String, ticks: usize, fit: &LagFit) -> Self {
        let mut curve = LagCurve::default();
        for p in &fit.curve {
            curve.t_s.push(p.t_s);
            curve.commanded.push(p.commanded);
            curve.measured.push(p.measured);
            curve.fitted.push(p.fitted);
        }
        Self {
            trial,
            ticks,
            tau_hat_s: fit.tau_hat_s,
            spread_s: fit.spread_s,
            standard_error_s: fit.standard_error_s,
            tau_safe_s: fit.tau_safe_s,
            gain: fit.gain,
            r_squared: fit.r_squared,
            reversals: fit.reversals,
            duration_s: fit.duration_s,
            segments: fit
                .segments
                .iter()
                .map(|s| LagSegmentReply {
                    start_s: s.start_s,
                    end_s: s.end_s,
                    tau_s: s.tau_s,
                })
                .collect(),
            curve,
            patch: LagPatch {
                tau_hat: fit.tau_safe_s,
            },
            applied: None,
        }
    }
}
