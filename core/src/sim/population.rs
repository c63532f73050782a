//! Simulated populations (issue 17): a spec of distributions over the
//! person's arm, their script, the robot's lag and the sensor's rate,
//! expanded with a seed into one [`RunSpec`] per person. The expansion is
//! deterministic and pure, so `tandem population`, `POST /api/experiments
//! {"population": …}` and Python's `tandem.population` (which calls this
//! very function) draw the same people bit for bit.
//!
//! Person `k`'s draws come from ChaCha8 keyed by `seed` on stream `k`, and
//! each drawn field reads its own block of that stream: person `k` is the
//! same whatever `n` is (the first 10 of 1000 are the 10 of 10), and
//! drawing one more field does not change the others.
//!
//! ```
//! use tandem_core::sim::population::{PopulationSpec, expand};
//! use tandem_core::params::ParamsPatch;
//!
//! let spec: PopulationSpec = serde_json::from_str(r#"{"scenario": "arc", "seed": 7,
//!     "draws": {"lever_m": {"uniform": {"lo": 0.4, "hi": 0.8}}}}"#).expect("valid");
//! let people = expand(&spec, 3, &ParamsPatch::default(), None).expect("valid");
//! assert_eq!(people.len(), 3);
//! assert!(people.iter().all(|p| (0.4..0.8).contains(&p.draws.lever_m)));
//! ```

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::run_spec::RunSpec;
use super::scenario::{MAX_SENSOR_HZ, ScenarioKind, ScenarioPatch};
use crate::params::ParamsPatch;

/// Most people one expansion may hold (bounds memory; a batch holds fewer).
pub const MAX_PEOPLE: usize = 1_000_000;
/// Most values a `choice` may list.
pub const MAX_CHOICES: usize = 1_000;
/// Draws a truncated normal may reject before it gives up (the validation
/// keeps the envelope's mass far above 1 / this).
const MAX_REJECTIONS: u32 = 100_000;
/// 32-bit words of a person's stream each field may read (2^20: room for
/// every rejection of a truncated normal).
const WORDS_PER_FIELD: u128 = 1 << 20;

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

/// What may vary between people; a field left out is the scenario's value
/// (its kind's default or `scenario_overrides`) for everyone.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PopulationDraws {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub person_stiffness_n_per_m: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub person_damping_ns_per_m: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lever_m: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub move_time_s: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_lag_s: Option<Distribution>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_hz: Option<Distribution>,
}

/// A population spec (the JSON of `tandem population --spec`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PopulationSpec {
    /// Which experiment every person performs.
    pub scenario: ScenarioKind,
    /// The seed of the draws.
    pub seed: u64,
    /// Scenario keys fixed for everyone, under the draws.
    #[serde(default)]
    pub scenario_overrides: ScenarioPatch,
    /// The distributions.
    #[serde(default)]
    pub draws: PopulationDraws,
}

/// One person's values of the drawable fields, as their run resolves them
/// (drawn, or the scenario's), in the table's order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[allow(missing_docs)]
pub struct PersonDraws {
    pub person_stiffness_n_per_m: f64,
    pub person_damping_ns_per_m: f64,
    pub lever_m: f64,
    pub move_time_s: f64,
    pub distance_m: f64,
    pub angle_deg: f64,
    pub robot_lag_s: f64,
    pub sensor_hz: f64,
}

/// One drawn person: their index, values, and the run that simulates them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Person {
    /// Index in the population (0-based).
    pub person: usize,
    /// The values of the drawable fields.
    pub draws: PersonDraws,
    /// The run (the caller's parameters and `bap` included).
    pub spec: RunSpec,
}

/// A spec that breaks a rule: the field by its JSON path and the rule.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("invalid `{field}`: {rule}")]
pub struct PopulationError {
    /// Path of the offending field (`draws.lever_m.uniform.lo`, `n`).
    pub field: String,
    /// The rule it broke.
    pub rule: &'static str,
}

fn invalid(field: impl Into<String>, rule: &'static str) -> PopulationError {
    PopulationError {
        field: field.into(),
        rule,
    }
}

/// The validity rule of a drawable field, as `Scenario::validate` has it.
#[derive(Debug, Clone, Copy)]
struct Envelope {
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

const POSITIVE: Envelope = Envelope {
    lo: 0.0,
    lo_inclusive: false,
    hi: f64::MAX,
    rule: "every value must be finite and > 0 (the scenario's rule)",
};
const NON_NEGATIVE: Envelope = Envelope {
    lo: 0.0,
    lo_inclusive: true,
    hi: f64::MAX,
    rule: "every value must be finite and ≥ 0 (the scenario's rule)",
};
const FINITE: Envelope = Envelope {
    lo: f64::MIN,
    lo_inclusive: true,
    hi: f64::MAX,
    rule: "every value must be finite (the scenario's rule)",
};
const SENSOR: Envelope = Envelope {
    lo: 0.0,
    lo_inclusive: false,
    hi: MAX_SENSOR_HZ,
    rule: "every value must be finite, > 0 and ≤ 10000 Hz (the scenario's rule)",
};

impl PopulationDraws {
    /// The drawable fields in their fixed order (the order of their blocks
    /// in a person's stream and of the table's columns).
    fn fields(&self) -> [(&'static str, Option<&Distribution>, Envelope); 8] {
        [
            (
                "person_stiffness_n_per_m",
                self.person_stiffness_n_per_m.as_ref(),
                POSITIVE,
            ),
            (
                "person_damping_ns_per_m",
                self.person_damping_ns_per_m.as_ref(),
                NON_NEGATIVE,
            ),
            ("lever_m", self.lever_m.as_ref(), POSITIVE),
            ("move_time_s", self.move_time_s.as_ref(), POSITIVE),
            ("distance_m", self.distance_m.as_ref(), FINITE),
            ("angle_deg", self.angle_deg.as_ref(), FINITE),
            ("robot_lag_s", self.robot_lag_s.as_ref(), NON_NEGATIVE),
            ("sensor_hz", self.sensor_hz.as_ref(), SENSOR),
        ]
    }
}

/// Checks one distribution against its rules and its field's envelope.
fn validate(path: &str, d: &Distribution, env: Envelope) -> Result<(), PopulationError> {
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
fn draw(d: &Distribution, env: Envelope, rng: &mut ChaCha8Rng) -> Option<f64> {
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

/// Validates `spec` and `n` (1 ≤ n ≤ [`MAX_PEOPLE`]) without drawing.
///
/// # Errors
/// The first field that breaks its rule.
pub fn validate_spec(spec: &PopulationSpec, n: usize) -> Result<(), PopulationError> {
    if n == 0 || n > MAX_PEOPLE {
        return Err(invalid("n", "must be at least 1 and at most 1000000"));
    }
    for (name, d, env) in spec.draws.fields() {
        if let Some(d) = d {
            validate(&format!("draws.{name}"), d, env)?;
        }
    }
    Ok(())
}

/// The `n` people of `spec`, each a run with `params` and `bap` (the
/// switches of `tandem sim`); the drawn values lie over
/// `scenario_overrides`. Every run is resolved here, so a run that would
/// be refused refuses the spec.
///
/// # Errors
/// The first field that breaks its rule: a distribution
/// (`draws.lever_m.uniform.lo`), `n`, or a resolved value
/// (`scenario_overrides.duration_s`, `params.k1`).
pub fn expand(
    spec: &PopulationSpec,
    n: usize,
    params: &ParamsPatch,
    bap: Option<bool>,
) -> Result<Vec<Person>, PopulationError> {
    expand_range(spec, 0, n, params, bap)
}

/// People `first .. first + n` of `spec`: the same people as those of
/// [`expand`] with that many more (person k does not depend on n), so a
/// population can be cut into chunks run apart (Python's Ray path) and
/// put back together bit for bit.
///
/// # Errors
/// As [`expand`]; `first` + `n` beyond [`MAX_PEOPLE`] is named `first`.
pub fn expand_range(
    spec: &PopulationSpec,
    first: usize,
    n: usize,
    params: &ParamsPatch,
    bap: Option<bool>,
) -> Result<Vec<Person>, PopulationError> {
    validate_spec(spec, n)?;
    if first.checked_add(n).is_none_or(|end| end > MAX_PEOPLE) {
        return Err(invalid("first", "first + n must be at most 1000000"));
    }
    let fields = spec.draws.fields();
    (first..first + n)
        .map(|person| {
            let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
            rng.set_stream(person as u64);
            let mut overrides = spec.scenario_overrides;
            let mut drawn = [None; 8];
            for (i, (name, d, env)) in fields.iter().enumerate() {
                let Some(d) = d else { continue };
                rng.set_word_pos(i as u128 * WORDS_PER_FIELD);
                drawn[i] = Some(draw(d, *env, &mut rng).ok_or_else(|| {
                    invalid(
                        format!("draws.{name}.normal"),
                        "too little mass inside the envelope",
                    )
                })?);
            }
            let [k, d, lever, mv, dist, angle, lag, hz] = drawn;
            let lay = |slot: &mut Option<f64>, v: Option<f64>| {
                if v.is_some() {
                    *slot = v;
                }
            };
            lay(&mut overrides.person_stiffness_n_per_m, k);
            lay(&mut overrides.person_damping_ns_per_m, d);
            lay(&mut overrides.lever_m, lever);
            lay(&mut overrides.move_time_s, mv);
            lay(&mut overrides.distance_m, dist);
            lay(&mut overrides.angle_deg, angle);
            lay(&mut overrides.robot_lag_s, lag);
            lay(&mut overrides.sensor_hz, hz);
            let run = RunSpec {
                scenario_overrides: overrides,
                params: *params,
                bap,
                ..RunSpec::new(spec.scenario)
            };
            let (s, _) = run.resolve().map_err(|e| PopulationError {
                field: e.field,
                rule: e.rule,
            })?;
            Ok(Person {
                person,
                draws: PersonDraws {
                    person_stiffness_n_per_m: s.person_stiffness_n_per_m,
                    person_damping_ns_per_m: s.person_damping_ns_per_m,
                    lever_m: s.lever_m,
                    move_time_s: s.move_time_s,
                    distance_m: s.distance_m,
                    angle_deg: s.angle_deg,
                    robot_lag_s: s.robot_lag_s,
                    sensor_hz: s.sensor_hz,
                },
                spec: run,
            })
        })
        .collect()
}

#[cfg(test)]
#[path = "population_tests.rs"]
mod tests;
