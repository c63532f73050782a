//! The sign check: a guided push, pull and twist in a shadow trial, which
//! proves before the robot moves that the wrench has DESIGN §3's signs
//! (f_x forward, f_y and τ_z to the left, counter-clockwise positive), that
//! the controller's would-be velocity follows it, and that every chamber
//! responds where it should. A swapped chamber, a mirrored mount or a dead
//! tube is found here, with the person at the object and the robot
//! standing, instead of by the robot's first step.
//!
//! Pure: the server feeds it the loop's records (u_h, chamber forces, the
//! would-be velocity) and files the report it returns; the same judging
//! runs in the tests against the stand-in cup's faults.
//!
//! Each step waits for the person: it starts counting once the chambers
//! have settled back to the rest baseline (so the last step's force does
//! not count for this one), counts the time the chambers are loaded, and
//! ends when they have been loaded for `hold_s`, or unanswered at
//! `step_timeout_s`.

mod judge;

pub use judge::SIGN_CHECK_NAMES;

use crate::mighty::WrenchMap;
use crate::protocol::preflight::PreflightReport;
use crate::protocol::sign_check::SignStep;

/// The sign check's thresholds; [`Default`] is what the server uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignCheckConfig {
    /// How long the rest baseline is averaged, s.
    pub rest_s: f64,
    /// How long each step's force must be held, s.
    pub hold_s: f64,
    /// When a step ends unanswered, s.
    pub step_timeout_s: f64,
    /// A chamber is loaded when its force moved this far from the rest
    /// baseline, N. Above the firmware's dead-zone (5 pressure units ×
    /// c ≈ 2.1 N becomes 0), so a 10 N push (2.5 N a chamber) counts.
    pub loaded_n: f64,
    /// A step's mean force must reach this along its axis, N.
    pub min_force_n: f64,
    /// A step's mean moment must reach this, N·m.
    pub min_moment_nm: f64,
    /// The rest baseline must be within this of zero force, N.
    pub rest_force_n: f64,
    /// … and of zero moment, N·m.
    pub rest_moment_nm: f64,
    /// A would-be velocity this small has no sign, m/s or rad/s.
    pub min_velocity: f64,
    /// A chamber responds when its mean change in some step reaches this, N.
    pub responds_n: f64,
}

impl Default for SignCheckConfig {
    fn default() -> Self {
        Self {
            rest_s: 2.0,
            hold_s: 2.0,
            step_timeout_s: 20.0,
            loaded_n: 1.5,
            min_force_n: 6.0,
            min_moment_nm: 0.3,
            rest_force_n: 4.0,
            rest_moment_nm: 0.3,
            min_velocity: 0.005,
            responds_n: 1.0,
        }
    }
}

/// One tick as the sign check reads it (from the loop's record).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SignSample {
    /// Loop time, s.
    pub t: f64,
    /// The person's wrench [f_x, f_y, τ_z] (N, N·m).
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N, compression positive).
    pub f: [f64; 4],
    /// The controller's (would-be) velocity [v_x, v_y, ω] (m/s, rad/s).
    pub v: [f64; 3],
}

/// Means over the samples of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct StepSums {
    pub n: u32,
    pub u_h: [f64; 3],
    pub f: [f64; 4],
    pub v: [f64; 3],
    /// Time the chambers were loaded, s.
    pub held_s: f64,
}

impl StepSums {
    fn add(&mut self, s: &SignSample) {
        self.n += 1;
        for i in 0..3 {
            self.u_h[i] += s.u_h[i];
            self.v[i] += s.v[i];
        }
        for i in 0..4 {
            self.f[i] += s.f[i];
        }
    }

    /// The means (zeros for no samples).
    pub fn mean(&self) -> Self {
        let n = f64::from(self.n.max(1));
        Self {
            n: self.n,
            u_h: self.u_h.map(|x| x / n),
            f: self.f.map(|x| x / n),
            v: self.v.map(|x| x / n),
            held_s: self.held_s,
        }
    }
}

/// What one [`SignCheck::step`] shows.
#[derive(Debug, Clone, PartialEq)]
pub enum SignProgress {
    /// Guiding: the step, how long it has held and waited, s.
    Step {
        /// The step in progress.
        step: SignStep,
        /// Time its force has been held.
        held_s: f64,
        /// Time since it began.
        elapsed_s: f64,
    },
    /// Every step is done: the verdict.
    Done(PreflightReport),
}

/// The guided steps as a state machine over the loop's ticks.
#[derive(Debug, Clone)]
pub struct SignCheck {
    config: SignCheckConfig,
    map: WrenchMap,
    step: usize,
    started_s: Option<f64>,
    last_t: Option<f64>,
    settled: bool,
    rest: StepSums,
    sums: [StepSums; 3],
    report: Option<PreflightReport>,
}

impl SignCheck {
    /// A check with `config`, judging chambers through `map` (the backend's
    /// wrench map).
    #[must_use]
    pub fn new(config: SignCheckConfig, map: WrenchMap) -> Self {
        Self {
            config,
            map,
            step: 0,
            started_s: None,
            last_t: None,
            settled: false,
            rest: StepSums::default(),
            sums: [StepSums::default(); 3],
            report: None,
        }
    }

    /// The thresholds.
    #[must_use]
    pub fn config(&self) -> &SignCheckConfig {
        &self.config
    }

    /// Takes one tick; the report once the last step ends (and from then
    /// on, unchanged).
    pub fn step(&mut self, s: &SignSample) -> SignProgress {
        if let Some(report) = &self.report {
            return SignProgress::Done(report.clone());
        }
        let dt = self.last_t.map_or(0.0, |last| (s.t - last).clamp(0.0, 0.1));
        self.last_t = Some(s.t);
        let started = *self.started_s.get_or_insert(s.t);
        let elapsed_s = s.t - started;
        if self.step == 0 {
            self.rest.add(s);
            if elapsed_s >= self.config.rest_s {
                self.next(s.t);
            }
        } else {
            self.take(s, dt);
            let held = self.sums[self.step - 1].held_s;
            if held >= self.config.hold_s || elapsed_s >= self.config.step_timeout_s {
                self.next(s.t);
            }
        }
        if let Some(report) = &self.report {
            return SignProgress::Done(report.clone());
        }
        let elapsed_s = self.started_s.map_or(0.0, |start| s.t - start);
        SignProgress::Step {
            step: SignStep::ALL[self.step],
            held_s: if self.step == 0 {
                elapsed_s.min(self.config.rest_s)
            } else {
                self.sums[self.step - 1].held_s
            },
            elapsed_s,
        }
    }

    /// A loaded tick of an active step is counted; an unloaded one lets
    /// the step begin (the person has let go of the last one).
    fn take(&mut self, s: &SignSample, dt: f64) {
        let base = self.rest.mean().f;
        let loaded = (0..4).any(|i| (s.f[i] - base[i]).abs() >= self.config.loaded_n);
        if !loaded {
            self.settled = true;
            return;
        }
        if self.settled {
            let sums = &mut self.sums[self.step - 1];
            sums.add(s);
            sums.held_s += dt;
        }
    }

    fn next(&mut self, t: f64) {
        self.step += 1;
        self.started_s = Some(t);
        self.settled = false;
        if self.step == SignStep::ALL.len() {
            self.report = Some(judge::judge(
                &self.config,
                &self.map,
                &self.rest.mean(),
                &self.sums.map(|s| s.mean()),
            ));
        }
    }
}

#[cfg(test)]
mod tests;
