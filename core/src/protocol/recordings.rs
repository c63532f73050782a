//! `GET /api/recordings` (the trials the recorder wrote) and the body of
//! `POST /api/calibration/record` (a raw-pressure recording for
//! `tandem calibrate`, answered as CSV).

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
