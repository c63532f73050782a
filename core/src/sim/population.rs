//! Simulated populations: a spec of distributions over the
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
use rand_chacha::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use super::population_dist::{Distribution, MAX_CHOICES};
use super::population_dist::{Envelope, FINITE, NON_NEGATIVE, POSITIVE, SENSOR, draw, validate};
use super::run_spec::RunSpec;
use super::scenario::{ScenarioKind, ScenarioPatch};
use crate::params::ParamsPatch;

/// Most people one expansion may hold (bounds memory; a batch holds fewer).
pub const MAX_PEOPLE: usize = 1_000_000;
/// 32-bit words of a person's stream each field may read (2^20: room for
/// every rejection of a truncated normal).
const WORDS_PER_FIELD: u128 = 1 << 20;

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

pub(super) fn invalid(field: impl Into<String>, rule: &'static str) -> PopulationError {
    PopulationError {
        field: field.into(),
        rule,
    }
}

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
