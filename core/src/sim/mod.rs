//! The embedded default backend (DESIGN §7): the Go1, the object on the
//! MIGHTY cup and the person, simulated well enough to rerun, compare and
//! extend the paper's two experiments without hardware. Pure: time comes in
//! as `dt`, nothing here reads a clock, spawns a thread or does I/O.
//!
//! - [`robot`]: first-order velocity tracking with limits, pose.
//! - [`cup`]: the person's force → chamber forces, detachment, the sampled
//!   and held sensor.
//! - [`person`]: arm impedance toward a minimum-jerk hand reference, or an
//!   operator's [`HandInput`].
//! - [`scenario`]: the flat JSON scenario file and its validation.
//! - [`world`]: [`SimWorld`], all of it stepped together (what a live
//!   server drives from its control thread).
//! - [`run`]: [`run_scenario`], controller and world coupled at 2 ms.
//! - [`run_spec`]: [`RunSpec`], one run of an experiment batch (and of
//!   `tandem sim`, and of Python's `tandem.sim`).
//! - [`run_log`]: [`write_run_log`], a run written as its log CSV.
//! - [`population`], [`population_table`]: seeded populations of people
//!   expanded to runs, their table and summary.
//! - [`metrics`], [`passivity`]: what a run measured.
//!
//! ```
//! use tandem_core::params::Params;
//! use tandem_core::sim::{Scenario, ScenarioKind, run_scenario};
//!
//! let arc = Scenario::new(ScenarioKind::Arc);
//! let off = run_scenario(&arc, Params { bap: false, ..Params::default() }, |_, _| {})
//!     .expect("valid");
//! assert!(off.detached, "without the barrier the quick arc tears the object off");
//! ```

pub mod calibration_trial;
pub mod cup;
pub mod damped_end;
pub mod metrics;
pub mod passivity;
pub mod person;
pub mod population;
mod population_dist;
pub mod population_table;
pub mod robot;
pub mod run;
pub mod run_log;
pub mod run_spec;
pub mod scenario;
pub mod sensor_channel;
pub mod world;

pub use metrics::Metrics;
pub use person::{HandInput, PersonMode, PersonModel};
pub use run::{SimError, run_scenario, run_scenario_rows, tick_count};
pub use run_log::{RunLogError, write_run_log};
pub use run_spec::{RunSpec, RunSpecError};
pub use scenario::{Scenario, ScenarioError, ScenarioKind, ScenarioParseError, ScenarioPatch};
pub use world::{SimSample, SimWorld};

#[cfg(test)]
mod tests;

#[cfg(test)]
mod paper_golden_tests;
