//! What the plausibility gate says about a sample: the verdict, the rule
//! and the field of a rejection, and the counters.

use serde::{Deserialize, Serialize};

/// The value a rule was broken on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SampleField {
    /// Chamber pressure p_1.
    P1,
    /// p_2.
    P2,
    /// p_3.
    P3,
    /// p_4.
    P4,
    /// Vacuum pressure p_v (p5 on the wire).
    PV,
    /// Chamber force f_1.
    F1,
    /// f_2.
    F2,
    /// f_3.
    F3,
    /// f_4.
    F4,
    /// u_h's f_x.
    FX,
    /// u_h's f_y.
    FY,
    /// u_h's τ_z.
    TauZ,
}

impl SampleField {
    /// Every field, in index order.
    pub const ALL: [Self; 12] = [
        Self::P1,
        Self::P2,
        Self::P3,
        Self::P4,
        Self::PV,
        Self::F1,
        Self::F2,
        Self::F3,
        Self::F4,
        Self::FX,
        Self::FY,
        Self::TauZ,
    ];
    pub(super) const PRESSURES: [Self; 4] = [Self::P1, Self::P2, Self::P3, Self::P4];
    pub(super) const FORCES: [Self; 4] = [Self::F1, Self::F2, Self::F3, Self::F4];
    pub(super) const WRENCH: [Self; 3] = [Self::FX, Self::FY, Self::TauZ];

    /// The wire name (`p1`…`p4`, `p_v`, `f1`…`f4`, `f_x`, `f_y`, `tau_z`).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::P1 => "p1",
            Self::P2 => "p2",
            Self::P3 => "p3",
            Self::P4 => "p4",
            Self::PV => "p_v",
            Self::F1 => "f1",
            Self::F2 => "f2",
            Self::F3 => "f3",
            Self::F4 => "f4",
            Self::FX => "f_x",
            Self::FY => "f_y",
            Self::TauZ => "tau_z",
        }
    }

    /// Position in [`Self::ALL`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Which rule a sample broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RejectReason {
    /// NaN or infinite.
    NonFinite,
    /// A raw pressure outside the sensor's range.
    Range,
    /// A chamber force outside its physical bound.
    ForceBound,
    /// Too far from the previous sample (and not confirmed).
    Jump,
}

impl RejectReason {
    /// Every reason, in index order.
    pub const ALL: [Self; 4] = [Self::NonFinite, Self::Range, Self::ForceBound, Self::Jump];

    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NonFinite => "non_finite",
            Self::Range => "range",
            Self::ForceBound => "force_bound",
            Self::Jump => "jump",
        }
    }

    /// Position in [`Self::ALL`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One rejection: the rule and the value it was broken on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Rejection {
    /// The rule.
    pub reason: RejectReason,
    /// The value.
    pub field: SampleField,
}

/// The gate's verdict on one sample.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Fit for the controller.
    #[default]
    Accepted,
    /// Not used: the loop holds zero while this sample is the latest.
    Rejected(Rejection),
    /// Rejected, and the last [`halt_after_rejections`](super::PlausibilityConfig::halt_after_rejections)
    /// samples all were: the loop halts, as for a stale sensor.
    Implausible(Rejection),
}

impl Verdict {
    /// The sample may be used.
    #[must_use]
    pub fn is_accepted(self) -> bool {
        self == Self::Accepted
    }

    /// Why it was rejected, if it was.
    #[must_use]
    pub fn rejection(self) -> Option<Rejection> {
        match self {
            Self::Accepted => None,
            Self::Rejected(r) | Self::Implausible(r) => Some(r),
        }
    }
}

/// Everything the gate has counted since it started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct GateCounts {
    /// Samples accepted.
    pub accepted: u64,
    /// Of those, accepted only because they confirmed a rejected step or
    /// continued a ramp.
    pub confirmed: u64,
    /// Samples rejected, per [`RejectReason::ALL`].
    pub by_reason: [u64; 4],
    /// Samples rejected, per [`SampleField::ALL`].
    pub by_field: [u64; 12],
    /// Times a run of rejections reached the halt bound.
    pub halts: u64,
    /// Rejected samples in a row now.
    pub consecutive: u32,
    /// The latest rejection.
    pub last: Option<Rejection>,
}

impl GateCounts {
    /// Samples rejected, all reasons.
    #[must_use]
    pub fn rejected(&self) -> u64 {
        self.by_reason.iter().sum()
    }
}
