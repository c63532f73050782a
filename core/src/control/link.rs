//! A link's health as the loop classifies it (robot UDP, cup serial): the
//! status the supervisor's fault policy reads and telemetry reports.

use serde::{Deserialize, Serialize};

/// Health of one link as the loop sees it.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum LinkStatus {
    /// Samples (or acknowledgements) arrive as expected.
    #[default]
    Ok,
    /// Connected, but nothing new for longer than the stale limit.
    Stale,
    /// Not connected.
    Down,
}

impl LinkStatus {
    /// Classifies a link from whether it is connected and the age of its
    /// newest sample against the stale limit.
    #[must_use]
    pub fn classify(connected: bool, age_s: f64, stale_after_s: f64) -> Self {
        if !connected {
            Self::Down
        } else if age_s.is_finite() && age_s <= stale_after_s {
            Self::Ok
        } else {
            Self::Stale
        }
    }

    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Stale => "stale",
            Self::Down => "down",
        }
    }
}
