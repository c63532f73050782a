//! How the damping factor ζ is chosen each tick: the paper's power-based
//! law, or ζ held at one end of its range (DESIGN §3 step 2).

use serde::{Deserialize, Serialize};

use super::{ChoiceValue, ParamError};

/// How the damping factor ζ is chosen each tick (DESIGN §3 step 2).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum DampingMode {
    /// The paper's power-based law, eq. (damping_factor).
    #[default]
    Variable,
    /// ζ fixed at `zeta_low`.
    Low,
    /// ζ fixed at `zeta_high`.
    High,
}

impl DampingMode {
    /// The wire name ("variable" | "low" | "high").
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Variable => "variable",
            Self::Low => "low",
            Self::High => "high",
        }
    }
}

impl ChoiceValue for DampingMode {
    const ALL: &'static [Self] = &[Self::Variable, Self::Low, Self::High];
    const LABELS: &'static [&'static str] = &["variable", "low", "high"];
    const NULL_RULE: &'static str =
        "null is not one of \"variable\", \"low\", \"high\" (leave the key out to keep it)";
}

impl std::str::FromStr for DampingMode {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "variable" => Ok(Self::Variable),
            "low" => Ok(Self::Low),
            "high" => Ok(Self::High),
            _ => Err(ParamError {
                field: "damping_mode",
                rule: "must be one of \"variable\", \"low\", \"high\"",
            }),
        }
    }
}
