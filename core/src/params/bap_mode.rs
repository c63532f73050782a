//! Which chamber forces the barrier is evaluated on: the held
//! sample, as the paper writes it, or forces predicted at every tick from
//! the robot's own commanded motion (the predictive BAP,
//! [`crate::barrier::predictive`], `docs/controller.md` "The predictive BAP").

use serde::{Deserialize, Serialize};

use super::{ChoiceValue, ParamError};

/// How the barrier of DESIGN §3 step 3 sees the chamber forces.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum BapMode {
    /// The paper's law: the barrier on the held sample f (DESIGN §3).
    #[default]
    Paper,
    /// The barrier on f̂ = f^j + d·(ŝ·Δe + b̂·Δω), the forces predicted for
    /// the moment the command takes effect.
    Predictive,
    /// The predictive barrier with ŝ, b̂ estimated online (recursive least
    /// squares, [`crate::barrier::rls`]), biased to the safe side; the
    /// paper's law until the estimate has converged.
    Adaptive,
}

impl BapMode {
    /// The wire name ("paper" | "predictive" | "adaptive").
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Paper => "paper",
            Self::Predictive => "predictive",
            Self::Adaptive => "adaptive",
        }
    }
}

impl ChoiceValue for BapMode {
    const ALL: &'static [Self] = &[Self::Paper, Self::Predictive, Self::Adaptive];
    const LABELS: &'static [&'static str] = &["paper", "predictive", "adaptive"];
    const NULL_RULE: &'static str =
        "null is not one of \"paper\", \"predictive\", \"adaptive\" (leave the key out to keep it)";
}

impl std::str::FromStr for BapMode {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "paper" => Ok(Self::Paper),
            "predictive" => Ok(Self::Predictive),
            "adaptive" => Ok(Self::Adaptive),
            _ => Err(ParamError {
                field: "bap_mode",
                rule: "must be one of \"paper\", \"predictive\", \"adaptive\"",
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_roundtrip_and_unknown_is_refused_by_field() {
        for m in [BapMode::Paper, BapMode::Predictive, BapMode::Adaptive] {
            assert_eq!(m.as_str().parse::<BapMode>(), Ok(m));
            assert_eq!(
                serde_json::to_string(&m).expect("ser"),
                format!("\"{}\"", m.as_str())
            );
        }
        assert_eq!(BapMode::default(), BapMode::Paper);
        assert_eq!(
            "Paper".parse::<BapMode>().map_err(|e| e.field),
            Err("bap_mode")
        );
    }
}
