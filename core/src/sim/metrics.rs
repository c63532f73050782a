//! Per-run metrics (DESIGN §7), accumulated tick by tick without storing
//! the run, and their JSON form (the keys of DESIGN §7, plus `effort`: the
//! human-effort metrics of [`crate::effort`]).

use serde::{Deserialize, Serialize};

use super::scenario::{Scenario, ScenarioKind};
use super::world::SimSample;
use crate::effort::{EffortAccumulator, EffortMetrics};
use crate::logs::format::LogRow;
use crate::params::Params;

/// Band (m) around the translation target that counts as settled.
pub const SETTLE_BAND_M: f64 = 0.02;
/// Band (°) around the arc's angle that counts as settled.
pub const SETTLE_BAND_DEG: f64 = 2.0;

/// One run's outcome. Pose and speed are the robot's actual (simulated)
/// motion; energy and f_m are the controller's, as logged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Metrics {
    /// E at the end of the run (J): ∫ v · u_h dt, the energy the person
    /// transferred to the admittance (paper §V).
    pub energy_j: f64,
    /// The object dropped.
    pub detached: bool,
    /// When (s); `null` if it was held.
    pub detached_at_s: Option<f64>,
    /// Lowest true chamber force (N) while attached (including the tick
    /// that broke the seal).
    pub min_chamber_force_n: f64,
    /// Lowest f_m (N) the controller computed from its (held) samples.
    pub min_f_m_n: f64,
    /// Translate: time (s) after which the robot's x stays within 2 cm of
    /// the target; arc: θ within 2° of the angle. `null` if it never settles.
    pub settle_time_s: Option<f64>,
    /// Translate: max over the run of (x − target) along the move, ≥ 0
    /// (m); arc: 0.
    pub overshoot_m: f64,
    /// The robot's pose [x (m), y (m), θ (rad)] at the end.
    pub final_pose: [f64; 3],
    /// Largest |v_xy| (m/s) of the robot's actual velocity.
    pub peak_speed: f64,
    /// The person's effort over the run, from the log rows
    /// ([`crate::effort`]): the same function as a live trial's.
    pub effort: EffortMetrics,
}

/// Accumulates [`Metrics`] along a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MetricsAccumulator {
    kind: ScenarioKind,
    /// Target: x (m) for translate, θ (rad) for arc, signed.
    target: f64,
    band: f64,
    energy_j: f64,
    detached_at_s: Option<f64>,
    min_chamber_force_n: f64,
    min_f_m_n: f64,
    /// When the robot last entered the band (s); `None` while outside.
    entered_s: Option<f64>,
    overshoot_m: f64,
    final_pose: [f64; 3],
    peak_speed: f64,
    ticks: u64,
    /// The barrier threshold f0 (N) of the run's parameters.
    f0_n: f64,
    effort: EffortAccumulator,
}

impl MetricsAccumulator {
    /// An empty accumulator for `scenario` run with `params`.
    #[must_use]
    pub fn new(scenario: &Scenario, params: &Params) -> Self {
        let (target, band) = match scenario.kind {
            ScenarioKind::Translate => (scenario.distance_m, SETTLE_BAND_M),
            ScenarioKind::Arc => (
                scenario.angle_deg.to_radians(),
                SETTLE_BAND_DEG.to_radians(),
            ),
        };
        Self {
            kind: scenario.kind,
            target,
            band,
            energy_j: 0.0,
            detached_at_s: None,
            min_chamber_force_n: f64::INFINITY,
            min_f_m_n: f64::INFINITY,
            entered_s: None,
            overshoot_m: 0.0,
            final_pose: [0.0; 3],
            peak_speed: 0.0,
            ticks: 0,
            f0_n: params.f0,
            effort: EffortAccumulator::new(),
        }
    }

    /// Takes one tick: its log row and the world sample the controller used.
    pub fn push(&mut self, row: &LogRow, sample: &SimSample) {
        self.ticks += 1;
        self.effort.push(row, self.f0_n);
        self.energy_j = row.tick.energy_j;
        self.min_f_m_n = self.min_f_m_n.min(row.tick.f_m);
        if self.detached_at_s.is_none() {
            let lowest = sample
                .true_f_n
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            self.min_chamber_force_n = self.min_chamber_force_n.min(lowest);
            self.detached_at_s = sample.detached_at_s;
        }
        let pose = sample.robot_pose;
        let value = match self.kind {
            ScenarioKind::Translate => pose[0],
            ScenarioKind::Arc => pose[2],
        };
        if (value - self.target).abs() <= self.band {
            self.entered_s.get_or_insert(sample.time_s);
        } else {
            self.entered_s = None;
        }
        if self.kind == ScenarioKind::Translate {
            let sign = if self.target < 0.0 { -1.0 } else { 1.0 };
            self.overshoot_m = self.overshoot_m.max(sign * (value - self.target));
        }
        self.final_pose = pose;
        let [vx, vy, _] = sample.robot_velocity;
        self.peak_speed = self.peak_speed.max(vx.hypot(vy));
    }

    /// The metrics so far.
    #[must_use]
    pub fn finish(&self) -> Metrics {
        let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
        Metrics {
            energy_j: self.energy_j,
            detached: self.detached_at_s.is_some(),
            detached_at_s: self.detached_at_s,
            min_chamber_force_n: finite_or_zero(self.min_chamber_force_n),
            min_f_m_n: finite_or_zero(self.min_f_m_n),
            settle_time_s: self.entered_s,
            overshoot_m: self.overshoot_m,
            final_pose: self.final_pose,
            peak_speed: self.peak_speed,
            effort: self.effort.finish(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::admittance::TickOutput;

    fn tick(acc: &mut MetricsAccumulator, t: f64, x: f64, f_m: f64) {
        let row = LogRow {
            time_s: t,
            tick: TickOutput {
                energy_j: t,
                f_m,
                ..TickOutput::default()
            },
            detached: false,
        };
        let sample = SimSample {
            time_s: t,
            robot_pose: [x, 0.0, 0.0],
            robot_velocity: [x, 0.0, 0.0],
            true_f_n: [-f_m; 4],
            ..SimSample::default()
        };
        acc.push(&row, &sample);
    }

    #[test]
    fn settle_and_overshoot_by_hand() {
        let s = Scenario::new(ScenarioKind::Translate); // target 1 m
        let mut acc = MetricsAccumulator::new(&s, &Params::default());
        let xs = [0.0, 0.5, 0.99, 1.05, 1.01, 0.97, 1.0, 1.005];
        for (k, x) in xs.iter().enumerate() {
            tick(
                &mut acc,
                f64::from(u8::try_from(k).expect("small")),
                *x,
                10.0,
            );
        }
        let m = acc.finish();
        // Last outside the ±2 cm band at t = 5 (x = 0.97), inside from t = 6.
        assert_eq!(m.settle_time_s, Some(6.0));
        assert!((m.overshoot_m - 0.05).abs() < 1e-12);
        assert_eq!(m.final_pose, [1.005, 0.0, 0.0]);
        assert!((m.peak_speed - 1.05).abs() < 1e-12);
        assert_eq!(m.energy_j, 7.0);
        assert!(!m.detached);
        assert_eq!(m.detached_at_s, None);
        // Ending outside the band: not settled.
        tick(&mut acc, 8.0, 1.2, 10.0);
        assert_eq!(acc.finish().settle_time_s, None);
    }

    #[test]
    fn json_keys_are_design_7() {
        let m =
            MetricsAccumulator::new(&Scenario::new(ScenarioKind::Arc), &Params::default()).finish();
        let v = serde_json::to_value(m).expect("serialise");
        let mut keys: Vec<&str> = v
            .as_object()
            .expect("object")
            .keys()
            .map(String::as_str)
            .collect();
        keys.sort_unstable();
        assert_eq!(
            keys,
            [
                "detached",
                "detached_at_s",
                "effort",
                "energy_j",
                "final_pose",
                "min_chamber_force_n",
                "min_f_m_n",
                "overshoot_m",
                "peak_speed",
                "settle_time_s"
            ]
        );
        assert!(v["detached_at_s"].is_null());
    }
}
