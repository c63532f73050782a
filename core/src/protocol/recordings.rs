//! `GET /api/recordings` (the trials the recorder wrote) and the body of
//! `POST /api/calibration/record` (a raw-pressure recording for
//! `tandem calibrate`, answered as CSV), and those of `POST
//! /api/calibration/bap` (the predictive BAP fitted to a recorded trial).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The body of `GET /api/recordings`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RecordingList {
    /// Where recordings are written; `null` when recording is off.
    pub dir: Option<String>,
    /// The trials, oldest first.
    pub recordings: Vec<RecordingInfo>,
    /// Records the recorder dropped (it never slows the loop).
    pub dropped: u64,
}

/// One trial on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct RecordingInfo {
    /// File stem (`trial-YYYYMMDD-HHMMSS-NNN`).
    pub name: String,
    /// Size (bytes) of the log CSV.
    pub csv_bytes: u64,
    /// Size (bytes) of the MCAP file.
    pub mcap_bytes: u64,
    /// Download paths under `/api/recordings/`.
    pub files: Vec<String>,
    /// The trial's labels (from `NAME.trial.json`; `null` without one).
    #[serde(default)]
    pub labels: Option<crate::protocol::trial::TrialLabels>,
    /// Its human-effort metrics so far (`null` without a trial file).
    #[serde(default)]
    pub metrics: Option<crate::effort::EffortMetrics>,
    /// The trial has ended and its files are final.
    #[serde(default)]
    pub complete: bool,
}

/// The body of `POST /api/calibration/record` (go1 backend).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RecordRequest {
    /// How long to record (s), 0 < duration_s ≤ 600.
    pub duration_s: f64,
}

/// The body of `POST /api/calibration/bap`: fit the predictive BAP's ŝ, b̂
/// to a recorded trial's log, as `tandem calibrate bap` does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BapFitRequest {
    /// The trial's name (`GET /api/recordings`): its `NAME.csv` is read.
    pub trial: String,
    /// The robot's lag τ̂ (s) to fit at, when known from its own response;
    /// absent: the τ̂ of 0.002 s, 0.01 … 0.4 s that fits best.
    #[serde(default)]
    pub tau_hat: Option<f64>,
    /// Apply the fit's patch through `PATCH /api/params`'s rules once it
    /// is made; a refused fit applies nothing.
    #[serde(default)]
    pub apply: bool,
}

/// The reply of `POST /api/calibration/bap`: a fit every rule takes. The
/// patch is not applied: `PATCH /api/params` with it (and `"bap_mode":
/// "predictive"`) is the operator's own step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BapFitReply {
    /// The trial fitted.
    pub trial: String,
    /// Distinct sensor samples used.
    pub samples: usize,
    /// Ticks read, up to the first detached one.
    pub ticks: usize,
    /// R² of the regression Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ.
    pub r_squared: f64,
    /// ŝ, b̂ as estimated (N/rad, N·s/rad), before the safe side.
    pub estimate: [f64; 2],
    /// Their standard errors.
    pub standard_errors: [f64; 2],
    /// `{"s_hat", "b_hat", "tau_hat"}` for `PATCH /api/params`: ŝ two
    /// standard errors up, b̂ two down (the safe side, docs/controller.md).
    pub patch: BapPatch,
    /// With `apply`: the set the loop applied; otherwise `null`.
    pub applied: Option<crate::params::Params>,
}

/// The predictive BAP's constants as a parameter patch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BapPatch {
    /// ŝ (N/rad).
    pub s_hat: f64,
    /// b̂ (N·s/rad).
    pub b_hat: f64,
    /// τ̂ (s).
    pub tau_hat: f64,
}
