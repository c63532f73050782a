//! The calibration trial of the predictive BAP: the person
//! holds the object's end where it is while the robot turns back and forth
//! on the spot under a scripted yaw command, so that the chambers' heading
//! component moves with the robot's own heading and yaw rate and not with
//! the person's: the run that makes `tandem calibrate bap`'s regression
//! Δ²δ = ŝ·Δ²θ_ℓ + b̂·Δ²ω_ℓ identifiable. (One arc turns the robot one way
//! only; there the person's own motion dominates Δ²δ and the fit explains
//! little, R² 0.07–0.40 in docs/experiments.md.)
//!
//! The command is a linear chirp of the heading, θ_c(t) = A·sin φ(t) with
//! φ̇ = 2π·f(t) sweeping `start_hz` → `end_hz`, commanded as its rate
//! ω(t) = A·φ̇·cos φ: small in angle (a lab's ±1°), rich in frequency. A
//! lab drives the same through the drive console or `/ws/drive`
//! with the deadman held; in the simulator the scripted person's script is
//! held at its first pose, which is what a person asked to "hold still"
//! does.

use serde::{Deserialize, Serialize};

use super::person::PersonMode;
use super::scenario::{MAX_DURATION_S, Scenario, ScenarioError};
use super::world::{SimSample, SimWorld};
use crate::barrier::calibration::BapTick;
use crate::logs::replay::CONTROL_PERIOD_S;

/// The heading chirp of a calibration trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct YawChirp {
    /// A (rad): the heading's amplitude about where the trial began.
    pub amplitude_rad: f64,
    /// The chirp's first frequency (Hz).
    pub start_hz: f64,
    /// Its last frequency (Hz).
    pub end_hz: f64,
    /// Length of the trial (s).
    pub duration_s: f64,
}

impl Default for YawChirp {
    /// ±1° swept from 0.2 to 2 Hz over 20 s: up to 0.22 rad/s, inside the
    /// drive console's 0.6 rad/s.
    fn default() -> Self {
        Self {
            amplitude_rad: 1f64.to_radians(),
            start_hz: 0.2,
            end_hz: 2.0,
            duration_s: 20.0,
        }
    }
}

impl YawChirp {
    /// The guided calibration's cup excitation (docs/experiments.md, "A
    /// calibration that drops nothing"): ±0.5°, 0.5 → 2 Hz over 40 s (at
    /// most 0.11 rad/s and 1.4 rad/s², inside the drive's 0.6 rad/s and
    /// 2 rad/s²). Half the former amplitude: a stiff cup's 1.5 kN/rad
    /// moves the chambers by about 13 N at 0.5°, against the 46 N margin
    /// a resting cup has; the same top frequency, since the fit's second
    /// differences at 10 Hz see little below 0.5 Hz; twice as long, to
    /// average a noisy sensor down.
    pub const GUIDED: Self = Self {
        amplitude_rad: 0.5 * std::f64::consts::PI / 180.0,
        start_hz: 0.5,
        end_hz: 2.0,
        duration_s: 40.0,
    };
    /// The guard of the guided trial (N): once the held sample's margin
    /// f_m falls below the barrier's f0 (20 N, where the paper's barrier
    /// begins to act) the excitation stops and the robot comes to rest.
    pub const GUIDED_GUARD_F_M_N: f64 = 20.0;

    /// The commanded yaw rate ω (rad/s) at `t_s` into the trial.
    #[must_use]
    pub fn omega_at(&self, t_s: f64) -> f64 {
        let t = t_s.clamp(0.0, self.duration_s);
        let sweep = (self.end_hz - self.start_hz) / self.duration_s;
        let phase = std::f64::consts::TAU * (self.start_hz * t + 0.5 * sweep * t * t);
        let rate = std::f64::consts::TAU * (self.start_hz + sweep * t);
        self.amplitude_rad * rate * phase.cos()
    }
}

/// Runs the calibration trial of `scenario`'s person, cup, robot and
/// sensor (its script held at the first pose) under `chirp`, and returns
/// what the fit reads of each tick, up to the object's release if it lets
/// go; `sink` sees each tick's sample too.
///
/// # Errors
/// A scenario value that breaks its rule.
pub fn run_calibration_trial(
    scenario: &Scenario,
    chirp: &YawChirp,
    sink: impl FnMut(&BapTick, &SimSample),
) -> Result<Vec<BapTick>, ScenarioError> {
    run_yaw_trial(scenario, chirp.duration_s, |t| chirp.omega_at(t), sink)
}

/// [`run_calibration_trial`] with any yaw-rate command `omega_at(t)` (rad/s
/// at `t` s into the trial) for `duration_s`: the chirp, or the square
/// wave an operator's Q/E taps make through the drive's ramp.
///
/// # Errors
/// A scenario value that breaks its rule.
pub fn run_yaw_trial(
    scenario: &Scenario,
    duration_s: f64,
    omega_at: impl FnMut(f64) -> f64,
    sink: impl FnMut(&BapTick, &SimSample),
) -> Result<Vec<BapTick>, ScenarioError> {
    run_guarded_yaw_trial(scenario, duration_s, omega_at, f64::NEG_INFINITY, sink).map(|t| t.ticks)
}

/// A trial run under a guard: the ticks, and when the guard stopped it.
#[derive(Debug, Clone, PartialEq)]
pub struct GuardedTrial {
    /// What the fit reads, up to the stop (or the release).
    pub ticks: Vec<BapTick>,
    /// When the held sample's margin fell below the guard (s into the
    /// trial); `None` if it never did.
    pub stopped_at_s: Option<f64>,
    /// The least margin f_m = h(f) − f_min (N, the default f_min) of the
    /// held samples, and of the true chamber forces.
    pub min_f_m_n: f64,
    /// The object let go.
    pub detached: bool,
}

/// [`run_yaw_trial`] with a guard on the cup's margin, as the guided
/// calibration drives it: once the held sample's f_m = h(f) − f_min
/// (DESIGN §3 step 3, the default f_min) falls below `guard_f_m_n` the
/// excitation stops, the robot is commanded to rest, and the trial ends
/// 1 s later (what the dashboard does when it lets go of the deadman).
///
/// # Errors
/// A scenario value that breaks its rule.
pub fn run_guarded_yaw_trial(
    scenario: &Scenario,
    duration_s: f64,
    mut omega_at: impl FnMut(f64) -> f64,
    guard_f_m_n: f64,
    mut sink: impl FnMut(&BapTick, &SimSample),
) -> Result<GuardedTrial, ScenarioError> {
    let mut world = SimWorld::new(*scenario, PersonMode::Scripted)?;
    world.hold_script();
    let f_min = crate::params::Params::default().f_min;
    let margin = |f: &[f64; 4]| crate::barrier::smooth_min(f).0 - f_min;
    let dt_s = CONTROL_PERIOD_S;
    // A trial is no longer than a scenario may be (NaN: no ticks).
    let mut n = (duration_s.clamp(0.0, MAX_DURATION_S) / dt_s).round() as usize;
    let mut ticks = Vec::with_capacity(n);
    let mut sample = world.observe();
    let mut stopped_at_s = None;
    let mut min_f_m_n = f64::INFINITY;
    let mut k = 0usize;
    while k < n && !sample.detached {
        let held = margin(&sample.f_n);
        min_f_m_n = min_f_m_n.min(held).min(margin(&sample.true_f_n));
        #[allow(clippy::cast_precision_loss)] // k < 2^52
        let t = (k + 1) as f64 * dt_s;
        if stopped_at_s.is_none() && held < guard_f_m_n {
            stopped_at_s = Some(t);
            n = n.min(k + (1.0 / dt_s) as usize);
        }
        let omega = if stopped_at_s.is_some() {
            0.0
        } else {
            omega_at(t)
        };
        let tick = BapTick {
            dt_s,
            omega_cmd: omega,
            f: sample.f_n,
            gap: false,
        };
        sink(&tick, &sample);
        ticks.push(tick);
        sample = world.step([0.0, 0.0, omega], dt_s);
        k += 1;
    }
    Ok(GuardedTrial {
        ticks,
        stopped_at_s,
        min_f_m_n,
        detached: sample.detached,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::barrier::calibration::fit_at;
    use crate::sim::ScenarioKind;
    use crate::sim::cup::CHAMBER_SPACING_M;

    #[test]
    fn the_chirp_turns_the_heading_within_its_amplitude_and_back() {
        let chirp = YawChirp::default();
        let dt = CONTROL_PERIOD_S;
        let (mut theta, mut peak) = (0.0f64, 0.0f64);
        let n = (chirp.duration_s / dt).round() as u32;
        for k in 0..n {
            theta += chirp.omega_at(f64::from(k) * dt) * dt;
            peak = peak.max(theta.abs());
        }
        let a = chirp.amplitude_rad;
        assert!(peak <= a * 1.02 && peak >= a * 0.9, "{peak} against {a}");
        // ω = A·2π·f: the fastest turn is at the last frequency.
        let fastest = a * std::f64::consts::TAU * chirp.end_hz;
        assert!((chirp.omega_at(chirp.duration_s).abs() - fastest).abs() < fastest * 0.5);
        assert!(chirp.omega_at(0.0) > 0.0);
    }

    /// The arm's spring and damper on the object's end, which the robot's
    /// turn about its centre moves by R = lever + cup offset per radian,
    /// are a moment of lever·R·(K, D) on the cup, so the chambers' heading
    /// component moves by lever·R·(K, D)/(2b): what the trial recovers.
    #[test]
    fn the_trial_recovers_the_arms_constants_at_the_robots_lag() {
        let s = Scenario {
            sensor_hz: 50.0,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let mut seen = 0;
        let ticks = run_calibration_trial(&s, &YawChirp::default(), |_, sample| {
            seen += 1;
            assert!(!sample.detached);
        })
        .expect("valid");
        assert_eq!(ticks.len(), 10_000);
        assert_eq!(seen, ticks.len());
        let fit = fit_at(&ticks, s.robot_lag_s).expect("excited");
        let per = s.lever_m * s.end_radius_m() / (2.0 * CHAMBER_SPACING_M);
        let (k, d) = (s.person_stiffness_n_per_m, s.person_damping_ns_per_m);
        assert!(fit.r_squared > 0.99, "{fit:?}");
        assert!((fit.s_hat / (k * per) - 1.0).abs() < 0.05, "{fit:?}");
        assert!((fit.b_hat / (d * per) - 1.0).abs() < 0.05, "{fit:?}");
    }

    /// What a lab gets by hand: Shift+Q and Shift+E tapped in turn every
    /// 0.25 s at 20 % of the drive's 0.6 rad/s, each step ramped at its
    /// 2 rad/s² (`control::drive`). The fit needs no chirp.
    #[test]
    fn key_taps_through_the_drives_ramp_calibrate_as_well_as_the_chirp() {
        let s = Scenario {
            sensor_hz: 10.0,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let (target, accel, half_period) = (0.2 * 0.6, 2.0, 0.25);
        let mut omega = 0.0f64;
        let keys = |t: f64| {
            let sign = if ((t / half_period) as u64).is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            let step = accel * CONTROL_PERIOD_S;
            omega += (sign * target - omega).clamp(-step, step);
            omega
        };
        let ticks =
            run_yaw_trial(&s, 20.0, keys, |_, sample| assert!(!sample.detached)).expect("valid");
        let fit = fit_at(&ticks, s.robot_lag_s).expect("excited");
        let per = s.lever_m * s.end_radius_m() / (2.0 * CHAMBER_SPACING_M);
        assert!(fit.r_squared > 0.95, "{fit:?}");
        let s_model = s.person_stiffness_n_per_m * per;
        let b_model = s.person_damping_ns_per_m * per;
        assert!((fit.s_hat / s_model - 1.0).abs() < 0.1, "{fit:?} {s_model}");
        assert!((fit.b_hat / b_model - 1.0).abs() < 0.1, "{fit:?} {b_model}");
    }

    #[test]
    fn the_trial_ends_where_the_object_lets_go() {
        let s = Scenario::new(ScenarioKind::Translate);
        let violent = YawChirp {
            amplitude_rad: 20f64.to_radians(),
            ..YawChirp::default()
        };
        let ticks = run_calibration_trial(&s, &violent, |_, sample| {
            assert!(!sample.detached, "no tick after the release");
        })
        .expect("valid");
        assert!(ticks.len() < 10_000, "a 20° turn tears the object off");
        assert!(ticks.len() > 10, "not at once");
    }

    /// The stiff-cup person on a 4 s arc at 10 Hz behind a robot
    /// lagging 0.1 s: without the barrier and with the paper's the object
    /// drops; the predictive BAP with ŝ, b̂ from this person's calibration
    /// trial (fitted at the robot's lag) holds it (docs/experiments.md).
    #[test]
    fn the_predictive_bap_calibrated_on_the_trial_holds_where_the_others_drop() {
        use crate::params::{BapMode, Params};
        use crate::sim::{PersonModel, run_scenario};
        let person = Scenario {
            person_model: PersonModel::DampedEnd,
            person_stiffness_n_per_m: 150.0,
            person_damping_ns_per_m: 30.0,
            sensor_hz: 10.0,
            robot_lag_s: 0.1,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let trial = run_calibration_trial(&person, &YawChirp::default(), |_, _| {}).expect("ok");
        let fit = fit_at(&trial, 0.1).expect("excited");
        assert!(fit.r_squared > 0.98, "{fit:?}");
        let arc = Scenario {
            move_time_s: 4.0,
            duration_s: person.start_delay_s + 7.0,
            ..person
        };
        let run = |p: Params| run_scenario(&arc, p, |_, _| {}).expect("valid");
        let off = run(Params {
            bap: false,
            ..Params::default()
        });
        let paper = run(Params::default());
        let predictive = run(Params {
            bap_mode: BapMode::Predictive,
            s_hat: fit.s_hat,
            b_hat: fit.b_hat,
            tau_hat: 0.1,
            ..Params::default()
        });
        assert!(off.detached && paper.detached, "{off:?} {paper:?}");
        assert!(!predictive.detached, "{fit:?}: {predictive:?}");
    }

    /// The guard stops an excitation that would tear the object off
    /// while the cup still holds, and the guided chirp never reaches it
    /// for the stiff-cup person the unguarded chirp takes within 20 N of
    /// the limit.
    #[test]
    fn the_guard_stops_the_excitation_before_the_object_lets_go() {
        let s = Scenario::new(ScenarioKind::Translate);
        let violent = YawChirp {
            amplitude_rad: 4f64.to_radians(),
            ..YawChirp::default()
        };
        let run = |c: YawChirp, guard: f64| {
            run_guarded_yaw_trial(&s, c.duration_s, |t| c.omega_at(t), guard, |_, _| {})
                .expect("valid")
        };
        let unguarded = run(violent, f64::NEG_INFINITY);
        assert!(unguarded.detached && unguarded.stopped_at_s.is_none());
        let guarded = run(violent, YawChirp::GUIDED_GUARD_F_M_N);
        assert!(!guarded.detached, "{:?}", guarded.min_f_m_n);
        let stop = guarded.stopped_at_s.expect("the guard acted");
        assert!(guarded.ticks.len() as f64 * CONTROL_PERIOD_S <= stop + 1.0 + 1e-9);
        let stiff = Scenario {
            person_model: crate::sim::PersonModel::DampedEnd,
            person_stiffness_n_per_m: 250.0,
            person_damping_ns_per_m: 60.0,
            lever_m: 0.8,
            sensor_hz: 10.0,
            robot_lag_s: 0.12,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let margin = |c: YawChirp| {
            run_guarded_yaw_trial(
                &stiff,
                c.duration_s,
                |t| c.omega_at(t),
                f64::NEG_INFINITY,
                |_, _| {},
            )
            .expect("valid")
            .min_f_m_n
        };
        let (former, guided) = (margin(YawChirp::default()), margin(YawChirp::GUIDED));
        assert!(former < 25.0, "{former}");
        assert!(
            guided > YawChirp::GUIDED_GUARD_F_M_N + 10.0,
            "{guided} against {former}"
        );
    }

    #[test]
    fn a_broken_scenario_is_refused() {
        let s = Scenario {
            sensor_hz: f64::NAN,
            ..Scenario::default()
        };
        let e = run_calibration_trial(&s, &YawChirp::default(), |_, _| {}).expect_err("NaN");
        assert_eq!(e.field, "sensor_hz");
    }
}
