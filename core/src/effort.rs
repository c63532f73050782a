//! Human-effort metrics: what a trial asked of the person, from
//! its log rows alone, accumulated tick by tick without storing the trial.
//! One accumulator for every source of rows: `tandem sim` runs and
//! experiment batches (inside [`crate::sim::Metrics`] as `effort`) and live
//! trials (the recorder's `NAME.trial.json`).
//!
//! ```
//! use tandem_core::admittance::TickOutput;
//! use tandem_core::effort::EffortAccumulator;
//! use tandem_core::logs::format::{LogRow, grid_time_s};
//!
//! let mut effort = EffortAccumulator::new();
//! for k in 0..3 {
//!     let tick = TickOutput { u_h: [3.0, 4.0, -0.5], f_m: 2.0, dt_s: 0.002, ..TickOutput::default() };
//!     effort.push(&LogRow { time_s: grid_time_s(k, 2_000_000), tick, detached: false }, 5.0);
//! }
//! let m = effort.finish();
//! assert_eq!((m.peak_force_n, m.peak_moment_nm), (5.0, 0.5));
//! assert_eq!(m.time_in_barrier_s.to_string(), "0.006");
//! ```

use serde::{Deserialize, Serialize};

use crate::logs::format::{LogRow, ns_to_s, whole_ns};

/// What a trial (or a simulated run) asked of the person.
///
/// Every time is a sum or a pick of the rows' own times and `dt`s, kept
/// in whole nanoseconds where they are whole (the 2 ms grid always is), so
/// it prints exactly (`0.5`, not `0.49999999999998`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct EffortMetrics {
    /// E at the end (J): the energy the person put into the admittance,
    /// ∫ v · u_h dt (the last row's `E(J)`).
    pub energy_j: f64,
    /// Largest |(f_x, f_y)| (N) of the human wrench u_h.
    pub peak_force_n: f64,
    /// Largest |τ_z| (N·m) of the human wrench u_h.
    pub peak_moment_nm: f64,
    /// RMS (m/s³) of the translational jerk of the commanded velocity,
    /// |(j_x, j_y)|; see [`EffortAccumulator`] for the estimator. 0 with
    /// fewer than three rows.
    pub rms_jerk_xy: f64,
    /// RMS (rad/s³) of the jerk of the commanded yaw rate ω.
    pub rms_jerk_z: f64,
    /// Sign changes of the power P = v · u_h (the `Power(Watt)` column):
    /// force reversals against the motion. Exact zeros are skipped (a
    /// change is counted between the nonzero values around them).
    pub power_sign_changes: u64,
    /// Time (s) inside the barrier: Σ dt over the ticks with f_m < f0.
    pub time_in_barrier_s: f64,
    /// Lowest f_m (N) of the rows (0 if there were none).
    pub min_f_m_n: f64,
    /// Lowest chamber force f_i (N) over the four chambers of every row:
    /// the samples the controller used (0 if there were none).
    pub min_f_i_n: f64,
    /// A row was logged detached.
    pub detached: bool,
    /// The time (s) of the first detached row; `null` if none was.
    pub detached_at_s: Option<f64>,
}

/// Accumulates [`EffortMetrics`] row by row. Allocation-free and `Copy`,
/// so a recorder or a real-time thread may hold one.
///
/// **Jerk estimator.** With the commanded velocities v_k of consecutive
/// rows (`v_x`, `v_y`, `omega_z`) and each row's own `dt_k` (the period
/// that tick integrated over, which v_k ends), the acceleration over tick
/// k is a_k = (v_k − v_{k−1}) / dt_k and the jerk at row k is the second
/// divided difference j_k = (a_k − a_{k−1}) / ((dt_k + dt_{k−1}) / 2).
/// On the uniform 2 ms grid that is (v_k − 2 v_{k−1} + v_{k−2}) / dt²;
/// a ramp of constant acceleration gives 0 whatever the dt's. The RMS is
/// over the rows that have two predecessors (the first two have none);
/// a row whose `dt` is not finite and > 0 (a refused tick) restarts the
/// differences. `rms_jerk_xy` = √(mean(j_x² + j_y²)), `rms_jerk_z` =
/// √(mean(j_ω²)). The command is stepped (zero-order hold over each tick),
/// so the estimate is of the sampled signal; a sensor sample that jumps
/// shows as one large jerk pair.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EffortAccumulator {
    rows: u64,
    energy_j: f64,
    peak_force_n: f64,
    peak_moment_nm: f64,
    /// v and dt of the previous row, if it had a usable dt.
    prev: Option<([f64; 3], f64)>,
    /// The acceleration over the previous tick and its dt, if known.
    prev_accel: Option<([f64; 3], f64)>,
    jerk_xy_sq: f64,
    jerk_z_sq: f64,
    jerk_samples: u64,
    /// Sign of the last nonzero power (−1 or +1), 0 before any.
    power_sign: i8,
    power_sign_changes: u64,
    /// Σ dt inside the barrier of the dt's that are whole nanoseconds.
    barrier_ns: i128,
    /// Σ dt inside the barrier of the others (0 on any grid).
    barrier_rest_s: f64,
    min_f_m_n: f64,
    min_f_i_n: f64,
    detached_at_s: Option<f64>,
}

impl EffortAccumulator {
    /// An empty accumulator.
    #[must_use]
    pub fn new() -> Self {
        Self {
            min_f_m_n: f64::INFINITY,
            min_f_i_n: f64::INFINITY,
            ..Self::default()
        }
    }

    /// Takes one row with the barrier threshold `f0_n` (the parameter `f0`
    /// in force at that tick).
    pub fn push(&mut self, row: &LogRow, f0_n: f64) {
        let t = &row.tick;
        self.rows += 1;
        self.energy_j = t.energy_j;
        let force = t.u_h[0].hypot(t.u_h[1]);
        if force > self.peak_force_n {
            self.peak_force_n = force;
        }
        if t.u_h[2].abs() > self.peak_moment_nm {
            self.peak_moment_nm = t.u_h[2].abs();
        }
        self.push_jerk(t.v, t.dt_s);
        if t.power_w.is_finite() && t.power_w != 0.0 {
            let sign: i8 = if t.power_w > 0.0 { 1 } else { -1 };
            if self.power_sign != 0 && sign != self.power_sign {
                self.power_sign_changes += 1;
            }
            self.power_sign = sign;
        }
        if t.f_m < f0_n && t.dt_s.is_finite() && t.dt_s > 0.0 {
            match whole_ns(t.dt_s) {
                Some(ns) => self.barrier_ns += i128::from(ns),
                None => self.barrier_rest_s += t.dt_s,
            }
        }
        self.min_f_m_n = self.min_f_m_n.min(t.f_m);
        for f in t.f {
            self.min_f_i_n = self.min_f_i_n.min(f);
        }
        if row.detached && self.detached_at_s.is_none() {
            self.detached_at_s = Some(row.time_s);
        }
    }

    fn push_jerk(&mut self, v: [f64; 3], dt: f64) {
        if !(dt.is_finite() && dt > 0.0 && v.iter().all(|x| x.is_finite())) {
            self.prev = None;
            self.prev_accel = None;
            return;
        }
        if let Some((v_prev, _)) = self.prev {
            let a = [0, 1, 2].map(|i| (v[i] - v_prev[i]) / dt);
            if let Some((a_prev, dt_prev)) = self.prev_accel {
                let h = 0.5 * (dt + dt_prev);
                let j = [0, 1, 2].map(|i| (a[i] - a_prev[i]) / h);
                self.jerk_xy_sq += j[0] * j[0] + j[1] * j[1];
                self.jerk_z_sq += j[2] * j[2];
                self.jerk_samples += 1;
            }
            self.prev_accel = Some((a, dt));
        }
        self.prev = Some((v, dt));
    }

    /// Rows taken so far.
    #[must_use]
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// The metrics so far.
    #[must_use]
    pub fn finish(&self) -> EffortMetrics {
        let finite_or_zero = |x: f64| if x.is_finite() { x } else { 0.0 };
        let rms = |sum_sq: f64| {
            if self.jerk_samples == 0 {
                0.0
            } else {
                // a count of rows, far below 2^53
                (sum_sq / self.jerk_samples as f64).sqrt()
            }
        };
        let barrier = ns_to_s(self.barrier_ns);
        EffortMetrics {
            energy_j: self.energy_j,
            peak_force_n: self.peak_force_n,
            peak_moment_nm: self.peak_moment_nm,
            rms_jerk_xy: rms(self.jerk_xy_sq),
            rms_jerk_z: rms(self.jerk_z_sq),
            power_sign_changes: self.power_sign_changes,
            time_in_barrier_s: if self.barrier_rest_s == 0.0 {
                barrier
            } else {
                barrier + self.barrier_rest_s
            },
            min_f_m_n: finite_or_zero(self.min_f_m_n),
            min_f_i_n: finite_or_zero(self.min_f_i_n),
            detached: self.detached_at_s.is_some(),
            detached_at_s: self.detached_at_s,
        }
    }
}

/// The effort metrics of a whole log at one threshold `f0_n`.
#[must_use]
pub fn effort_metrics<'a>(rows: impl IntoIterator<Item = &'a LogRow>, f0_n: f64) -> EffortMetrics {
    let mut acc = EffortAccumulator::new();
    for row in rows {
        acc.push(row, f0_n);
    }
    acc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::admittance::TickOutput;
    use crate::logs::format::grid_time_s;

    /// A row at grid tick `k` (2 ms) with velocity `v`, power `p`, f_m.
    fn row(k: u64, v: [f64; 3], p: f64, f_m: f64) -> LogRow {
        LogRow {
            time_s: grid_time_s(k, 2_000_000),
            tick: TickOutput {
                v,
                power_w: p,
                f_m,
                f: [f_m + 1.0, f_m + 2.0, f_m + 3.0, f_m + 4.0],
                dt_s: 0.002,
                ..TickOutput::default()
            },
            detached: false,
        }
    }

    #[test]
    fn an_empty_trial_reads_zero() {
        let m = EffortAccumulator::new().finish();
        assert_eq!(m, EffortMetrics::default());
        let json = serde_json::to_value(m).expect("json");
        assert!(json["detached_at_s"].is_null());
        assert_eq!(json.as_object().expect("object").len(), 11);
    }

    #[test]
    fn power_sign_changes_skip_exact_zeros() {
        // + (0 skipped) − − (0 0 skipped) + (0) −: three reversals.
        let powers = [0.0, 1.0, 0.0, -2.0, -3.0, 0.0, 0.0, 4.0, 0.0, -0.5];
        let rows: Vec<LogRow> = (0u64..)
            .zip(powers)
            .map(|(k, p)| row(k, [0.0; 3], p, 10.0))
            .collect();
        assert_eq!(effort_metrics(&rows, 5.0).power_sign_changes, 3);
        // Only one sign, or only zeros: none.
        let same: Vec<LogRow> = (0..5).map(|k| row(k, [0.0; 3], 2.0, 10.0)).collect();
        assert_eq!(effort_metrics(&same, 5.0).power_sign_changes, 0);
        let zeros: Vec<LogRow> = (0..5).map(|k| row(k, [0.0; 3], 0.0, 10.0)).collect();
        assert_eq!(effort_metrics(&zeros, 5.0).power_sign_changes, 0);
    }

    #[test]
    fn a_constant_acceleration_ramp_has_no_jerk() {
        // v = a t on the 2 ms grid, a = (1.5 m/s², −0.5 m/s², 3 rad/s²).
        let rows: Vec<LogRow> = (0..500)
            .map(|k| {
                let t = grid_time_s(k, 2_000_000);
                row(k, [1.5 * t, -0.5 * t, 3.0 * t], 1.0, 10.0)
            })
            .collect();
        let m = effort_metrics(&rows, 5.0);
        assert!(m.rms_jerk_xy < 1e-6 && m.rms_jerk_z < 1e-6, "{m:?}");
        // Binary-exact steps: exactly 0, also across a period twice as long.
        let mut acc = EffortAccumulator::new();
        let mut v = 0.0;
        for (k, dt) in [0.25, 0.25, 0.5, 0.25, 0.5].into_iter().enumerate() {
            v += 2.0 * dt;
            let mut r = row(k as u64, [v, 0.0, -v], 1.0, 10.0);
            r.tick.dt_s = dt;
            acc.push(&r, 5.0);
        }
        let m = acc.finish();
        assert_eq!((m.rms_jerk_xy, m.rms_jerk_z), (0.0, 0.0));
    }

    #[test]
    fn jerk_by_hand() {
        // dt = 0.5 s. v_x: 0, 0, 1, 1 → a: 0, 2, 0 → j: 4, −4.
        // v_y: 0, 0, 0, 1 → a: 0, 0, 2 → j: 0, 4.
        // ω:   0, 1, 1, 1 → a: 2, 0, 0 → j: −4, 0.
        // rms_xy = √((16 + 0 + 16 + 16) / 2) = √24; rms_z = √(16 / 2) = √8.
        let vs = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ];
        let mut acc = EffortAccumulator::new();
        for (k, v) in (0u64..).zip(vs) {
            let mut r = row(k, v, 1.0, 10.0);
            r.tick.dt_s = 0.5;
            acc.push(&r, 5.0);
        }
        let m = acc.finish();
        assert!((m.rms_jerk_xy - 24f64.sqrt()).abs() < 1e-12, "{m:?}");
        assert!((m.rms_jerk_z - 8f64.sqrt()).abs() < 1e-12, "{m:?}");
        // Two rows: no jerk yet.
        assert_eq!(
            effort_metrics(&[row(0, [1.0; 3], 0.0, 1.0)], 5.0).rms_jerk_xy,
            0.0
        );
    }

    #[test]
    fn peaks_minima_barrier_time_and_detachment_by_hand() {
        let mut rows: Vec<LogRow> = (0..10).map(|k| row(k, [0.0; 3], 1.0, 10.0)).collect();
        rows[2].tick.u_h = [3.0, 4.0, 0.5];
        rows[5].tick.u_h = [-6.0, 8.0, -2.5];
        rows[7].tick.u_h = [7.0, 0.0, 1.0];
        // f_m < f0 = 5 at rows 3, 4 and 8 (exactly 5 at row 6 is not inside).
        for (k, f_m) in [(3, 4.0), (4, -1.0), (6, 5.0), (8, 2.0)] {
            rows[k].tick.f_m = f_m;
        }
        rows[4].tick.f = [3.0, -7.5, 2.0, 1.0];
        for r in &mut rows[6..] {
            r.detached = true;
        }
        rows[9].tick.energy_j = 1.25;
        let m = effort_metrics(&rows, 5.0);
        assert_eq!(m.peak_force_n, 10.0);
        assert_eq!(m.peak_moment_nm, 2.5);
        assert_eq!(m.time_in_barrier_s.to_string(), "0.006");
        assert_eq!(m.min_f_m_n, -1.0);
        assert_eq!(m.min_f_i_n, -7.5);
        assert!(m.detached);
        assert_eq!(
            m.detached_at_s.map(|t| t.to_string()).as_deref(),
            Some("0.012")
        );
        assert_eq!(m.energy_j, 1.25);
    }

    #[test]
    fn barrier_time_is_an_exact_grid_time() {
        // 2058 ticks of 2 ms: 4.116 s, where a running f64 sum of 0.002
        // reads 4.115999999999…
        let rows: Vec<LogRow> = (0..2058).map(|k| row(k, [0.0; 3], 1.0, 1.0)).collect();
        let m = effort_metrics(&rows, 5.0);
        assert_eq!(m.time_in_barrier_s.to_string(), "4.116");
        let naive: f64 = rows.iter().map(|r| r.tick.dt_s).sum();
        assert_ne!(naive.to_string(), "4.116", "the sum this replaces");
        // A dt that is not whole nanoseconds still counts.
        let mut odd = rows[0];
        odd.tick.dt_s = 1e-10;
        let m = effort_metrics(&[odd], 5.0);
        assert_eq!(m.time_in_barrier_s, 1e-10);
    }
}
