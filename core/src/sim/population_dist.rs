//! The distributions of a population spec: their rules, checked
//! against the envelope of the field they draw (its `Scenario::validate`
//! rule, so a drawn run is never refused), and their draws from a person's
//! ChaCha8 stream. Draws use only the stream and IEEE arithmetic (`ln`,
//! `exp`, `cos`, `sqrt` of std), so every caller of the one binary draws
//! the same bits.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::RngCore;
use serde::{Deserialize, Serialize};

use super::population::{PopulationError, invalid};
use super::scenario::MAX_SENSOR_HZ;

/// Most values a `choice` may list.
pub const MAX_CHOICES: usize = 1_000;
/// Draws a truncated normal may reject before it gives up (the validation
/// keeps the envelope's mass far above 1 / this).
const MAX_REJECTIONS: u32 = 100_000;

/// A distribution of one scenario value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Always this value.
    Fixed(f64),
    /// Uniform on [lo, hi).
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound (> lo).
        hi: f64,
    },
    /// Normal, truncated to [lo, hi] (when given) and to the field's
    /// envelope (its validity rule) by rejection.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Optional lower bound.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        lo: Option<f64>,
        /// Optional upper bound.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        hi: Option<f64>,
    },
    /// log x uniform on [ln lo, ln hi): scale parameters (stiffness, rate).
    LogUniform {
        /// Lower bound (> 0).
        lo: f64,
        /// Upper bound (> lo).
        hi: f64,
    },
    /// One of the values, each equally likely.
    Choice(Vec<f64>),
}

/// The validity rule of a drawable field, as `Scenario::validate` has it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Envelope {
    lo: f64,
    lo_inclusive: bool,
    hi: f64,
    rule: &'static str,
}

impl Envelope {
    fn contains(self, x: f64) -> bool {
        let above = if self.lo_inclusive {
            x >= self.lo
        } else {
            x > self.lo
        };
        x.is_finite() && above && x <= self.hi
    }
}

pub(super) const POSITIVE: Envelope = Envelope {
    lo: 0.0,
    lo_inclusive: false,
    hi: f64::MAX,
    rule: "every value must be finite and > 0 (the scenario's rule)",
};

pub(super) const NON_NEGATIVE: Envelope = Envelope {
    lo: 0.0,
    lo_inclusive: true,
    hi: f64::MAX,
    rule: "every value must be finite and ≥ 0 (the scenario's rule)",
};

pub(super) const FINITE: Envelope = Envelope {
    lo: f64::MIN,
    lo_inclusive: true,
    hi: f64::MAX,
    rule: "every value must be finite (the scenario's rule)",
};

pub(super) const SENSOR: Envelope = Envelope {
    lo: 0.0,
    lo_inclusive: false,
    hi: MAX_SENSOR_HZ,
    rule: "every value must be finite, > 0 and ≤ 10000 Hz (the scenario's rule)",
};

/// Checks one distribution against its rules and its field's envelope.
pub(super) fn validate(path: &str, d: &Distribution, env: Envelope) -> Result<(), PopulationError> {
    let inside = |name: &str, x: f64| {
        if env.contains(x) {
            Ok(())
        } else {
            Err(invalid(format!("{path}.{name}"), env.rule))
        }
    };
    match d {
        Distribution::Fixed(x) => {
            if !env.contains(*x) {
                return Err(invalid(format!("{path}.fixed"), env.rule));
            }
        }
        Distribution::Uniform { lo, hi } | Distribution::LogUniform { lo, hi } => {
            let kind = if matches!(d, Distribution::Uniform { .. }) {
                "uniform"
            } else {
                "log_uniform"
            };
            inside(&format!("{kind}.lo"), *lo)?;
            inside(&format!("{kind}.hi"), *hi)?;
            if kind == "log_uniform" && *lo <= 0.0 {
                return Err(invalid(format!("{path}.{kind}.lo"), "must be > 0"));
            }
            if hi <= lo {
                return Err(invalid(format!("{path}.{kind}.hi"), "must be > lo"));
            }
        }
        Distribution::Normal { mean, sd, lo, hi } => {
            if !mean.is_finite() {
                return Err(invalid(format!("{path}.normal.mean"), "must be finite"));
            }
            if !(sd.is_finite() && *sd > 0.0) {
                return Err(invalid(
                    format!("{path}.normal.sd"),
                    "must be finite and > 0",
                ));
            }
            for (name, b) in [("lo", lo), ("hi", hi)] {
                if let Some(b) = b {
                    inside(&format!("normal.{name}"), *b)?;
                }
            }
            if let (Some(lo), Some(hi)) = (lo, hi)
                && hi <= lo
            {
                return Err(invalid(format!("{path}.normal.hi"), "must be > lo"));
            }
            // Rejection needs mass: the kept interval must reach into
            // mean ± 3 sd by at least 0.1 sd (≥ 4e-4 of the draws kept).
            let keep_lo = lo.unwrap_or(env.lo).max(env.lo).max(mean - 3.0 * sd);
            let keep_hi = hi.unwrap_or(env.hi).min(env.hi).min(mean + 3.0 * sd);
            if keep_hi - keep_lo < 0.1 * sd {
                return Err(invalid(
                    format!("{path}.normal"),
                    "[lo, hi] and the field's envelope must overlap mean ± 3 sd by at least 0.1 sd",
                ));
            }
        }
        Distribution::Choice(values) => {
            if values.is_empty() || values.len() > MAX_CHOICES {
                return Err(invalid(
                    format!("{path}.choice"),
                    "must list 1 to 1000 values",
                ));
            }
            for (i, x) in values.iter().enumerate() {
                inside(&format!("choice[{i}]"), *x)?;
            }
        }
    }
    Ok(())
}

/// A uniform draw on [0, 1) with 53 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
    (rng.next_u64() >> 11) as f64 * SCALE
}

/// Draws one value of `d` (validated) from `rng`.
pub(super) fn draw(d: &Distribution, env: Envelope, rng: &mut ChaCha8Rng) -> Option<f64> {
    Some(match d {
        Distribution::Fixed(x) => *x,
        Distribution::Uniform { lo, hi } => lo + (hi - lo) * unit(rng),
        Distribution::LogUniform { lo, hi } => (lo.ln() + (hi.ln() - lo.ln()) * unit(rng)).exp(),
        Distribution::Choice(values) => {
            let k = (unit(rng) * values.len() as f64) as usize;
            values[k.min(values.len() - 1)]
        }
        Distribution::Normal { mean, sd, lo, hi } => {
            let lo = lo.unwrap_or(f64::MIN);
            let hi = hi.unwrap_or(f64::MAX);
            (0..MAX_REJECTIONS).find_map(|_| {
                // Box–Muller, one of the pair: u1 in (0, 1] keeps ln finite.
                let u1 = 1.0 - unit(rng);
                let u2 = unit(rng);
                let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                let x = mean + sd * z;
                (x >= lo && x <= hi && env.contains(x)).then_some(x)
            })?
        }
    })
}
