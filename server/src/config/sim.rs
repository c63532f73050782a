//! `[sim]` and `[sim.world]`: the embedded simulator's settings (DESIGN
//! §7), validated into the [`SimConfig`] the sim backend starts with.

use serde::Deserialize;
use tandem_core::sim::{Scenario, ScenarioError, ScenarioPatch};

use super::{ConfigError, invalid};

/// `[sim]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// The operator's hand falls back to zero after this long (ms).
    pub hand_timeout_ms: u64,
    /// `[sim.world]`: scenario-file keys (DESIGN §7) for the live world,
    /// laid under every scenario started through the API.
    pub world: ScenarioPatch,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            hand_timeout_ms: 500,
            world: ScenarioPatch::default(),
        }
    }
}

/// Sim settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// The hand falls back to zero when not refreshed for this long (s).
    pub hand_timeout_s: f64,
    /// The world the server starts with (the operator holds the object).
    pub scenario: Scenario,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            hand_timeout_s: 0.5,
            scenario: Scenario::default(),
        }
    }
}

impl SimSection {
    /// Checks `[sim]` and the world `[sim.world]` makes.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `sim.` or `sim.world.` key.
    pub fn validate(&self) -> Result<SimConfig, ConfigError> {
        if !(1..=60_000).contains(&self.hand_timeout_ms) {
            return Err(invalid("sim.hand_timeout_ms", "must be within 1..=60000"));
        }
        let scenario = Scenario::default().patched(&self.world);
        scenario
            .validate()
            .map_err(|ScenarioError { field, rule }| invalid(format!("sim.world.{field}"), rule))?;
        Ok(SimConfig {
            hand_timeout_s: self.hand_timeout_ms as f64 / 1000.0,
            scenario,
        })
    }
}
