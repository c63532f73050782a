//! The scenario runner: the paper's controller ([`Controller`]) and the
//! simulated world ([`SimWorld`]) coupled tick by tick on the 2 ms grid,
//! deterministic to the bit (no clocks, no randomness, one fixed order of
//! floating-point operations).

use thiserror::Error;

use super::metrics::{Metrics, MetricsAccumulator};
use super::person::PersonMode;
use super::scenario::{Scenario, ScenarioError};
use super::world::{SimSample, SimWorld};
use crate::admittance::{Controller, ControllerInput};
use crate::logs::format::{LogRow, grid_time_s};
use crate::logs::replay::{CONTROL_PERIOD_NS, CONTROL_PERIOD_S};
use crate::params::{ParamError, Params};

/// Why a run could not start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum SimError {
    /// A controller parameter breaks its rule.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A scenario value breaks its rule.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
}

/// Ticks of a run of `scenario`: t_k = k · 2 ms for k = 0 … n − 1 (exact
/// grid times: k · 2 000 000 ns divided once, so `4.116` prints as such), with
/// n = round(duration / 2 ms) (12 s: 6000 ticks).
#[must_use]
pub fn tick_count(scenario: &Scenario) -> u64 {
    let n = (scenario.duration_s / CONTROL_PERIOD_S).round();
    // validate() bounds duration to [0, 3600] s: n ≤ 1.8e6.
    n.max(0.0) as u64
}

/// Runs `scenario` with the controller `params`: at each tick k the
/// controller steps on the world's held sample, `sink` gets the tick's log
/// row (DESIGN §6; `detached` from the world) with the sample it used, and
/// the world walks one period on the new command. Returns the metrics.
///
/// # Errors
/// Invalid parameters or scenario (nothing runs).
pub fn run_scenario(
    scenario: &Scenario,
    params: Params,
    mut sink: impl FnMut(&LogRow, &SimSample),
) -> Result<Metrics, SimError> {
    let mut controller = Controller::new(params)?;
    let mut world = SimWorld::new(*scenario, PersonMode::Scripted)?;
    let mut metrics = MetricsAccumulator::new(scenario, &params);
    let dt_s = CONTROL_PERIOD_S;
    let mut sample = world.observe();
    for k in 0..tick_count(scenario) {
        let tick = controller.step(&ControllerInput {
            u_h: sample.u_h,
            f: sample.f_n,
            dt_s,
        });
        let row = LogRow {
            time_s: grid_time_s(k, CONTROL_PERIOD_NS),
            tick,
            detached: sample.detached,
        };
        metrics.push(&row, &sample);
        sink(&row, &sample);
        sample = world.step(tick.v, dt_s);
    }
    Ok(metrics.finish())
}

/// [`run_scenario`] keeping every log row in memory.
///
/// # Errors
/// Invalid parameters or scenario.
pub fn run_scenario_rows(
    scenario: &Scenario,
    params: Params,
) -> Result<(Vec<LogRow>, Metrics), SimError> {
    let capacity = usize::try_from(tick_count(scenario)).unwrap_or(0);
    let mut rows = Vec::with_capacity(capacity);
    let metrics = run_scenario(scenario, params, |row, _| rows.push(*row))?;
    Ok((rows, metrics))
}
