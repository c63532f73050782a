//! τ̂, the robot's velocity-tracking lag, measured from the robot link
//! itself: the yaw rate commanded against the heading the robot reports
//! (HighState's IMU yaw), over a back-and-forth drive without the object
//! on the cup. The chambers cannot give τ̂ (a compliant hold's own lag
//! looks like the robot's, docs/experiments.md); the robot's own response
//! can.
//!
//! The model is the one the predictive BAP runs (docs/controller.md, tick
//! step 5b): ω_ℓ += (v_z − ω_ℓ)·min(1, dt/τ̂), θ_ℓ += ω_ℓ·dt, driven by the
//! logged command, so the τ̂ fitted here is the τ̂ the controller needs,
//! whatever the robot's true dynamics are. For each τ of a log-spaced
//! grid the model's heading increments over [`WINDOW_S`] windows, scaled
//! by a tracking gain g fitted by least squares, are compared with the
//! robot's: SSE(τ) = Σy² − (Σyŷ)²/Σŷ². Increments rather than headings,
//! so an IMU's slow drift and the heading the drive began at drop out.
//! The grid's best τ is refined by a parabola through its neighbours (in
//! log τ). The spread is that of per-segment estimates: the drive is cut
//! at each reversal of the command, each half-cycle is fitted alone, and
//! the spread is their standard deviation (a bootstrap would resample
//! windows that are correlated through the lag; half-cycles are the
//! independent experiments the drive makes).

use thiserror::Error;

use crate::barrier::predictive::{BapPredictor, PredictorGains};

/// One tick of the drive, as the fit needs it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LagTick {
    /// The dt (s) the tick integrated over; after a gap, the time since
    /// the last tick kept.
    pub dt_s: f64,
    /// Ticks are missing before this one (a recorder that dropped
    /// records): the lag model is carried over the gap on the last
    /// command, and windows are left out for [`SETTLE_AFTER_GAP_S`].
    pub gap: bool,
    /// The yaw rate commanded this tick (rad/s).
    pub omega_cmd: f64,
    /// The heading the robot reported at this tick, before the command
    /// (rad; wrapped to ±π as an IMU reports it: unwrapped here).
    pub heading_rad: f64,
}

/// The increments compared: long enough that a trot's step-to-step yaw
/// wobble averages out, short next to a reversal's transient.
pub const WINDOW_S: f64 = 0.1;
/// A reversal: the command goes from at least this yaw rate one way to
/// at least this rate the other way (rad/s).
pub const REVERSAL_RAD_PER_S: f64 = 0.1;
/// The least number of reversals a drive must make: two back-and-forth
/// cycles, so at least three half-cycles give the spread.
pub const MIN_REVERSALS: usize = 4;
/// The least drive (s) fitted.
pub const MIN_DURATION_S: f64 = 4.0;
/// The least share of the heading increments' variance the fit explains.
pub const MIN_R_SQUARED: f64 = 0.9;
/// The robot's tracking gain must lie in this range: outside it, the
/// robot did not follow the command (standing, shadow mode, another
/// client driving it) and its lag means nothing.
pub const GAIN_RANGE: (f64, f64) = (0.5, 2.0);
/// After a gap, windows are left out for this long (s): the lag model's
/// state is off by what the missing commands would have moved it.
pub const SETTLE_AFTER_GAP_S: f64 = 0.5;
/// The least windows a half-cycle needs to be fitted alone.
const MIN_SEGMENT_WINDOWS: usize = 5;
/// The τ grid: log-spaced from 4 ms to 1 s in steps of 3 %.
const TAU_MIN_S: f64 = 0.004;
const TAU_MAX_S: f64 = 1.0;
const GRID_RATIO: f64 = 1.03;
/// The safe side: τ̂ is applied this many standard errors above its
/// estimate (docs/controller.md, "Calibrating ŝ, b̂, τ̂": a τ̂ set short
/// loses what the law holds, one set long costs little).
pub const SAFE_SIDE_SE: f64 = 2.0;
/// The most points of the fitted-versus-measured curve kept.
pub const MAX_CURVE_POINTS: usize = 1200;

/// One half-cycle's own estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagSegment {
    /// Where it begins and ends in the drive (s).
    pub start_s: f64,
    /// Its end (s).
    pub end_s: f64,
    /// Its τ (s).
    pub tau_s: f64,
}

/// One window of the fitted-versus-measured curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LagCurvePoint {
    /// The window's end in the drive (s).
    pub t_s: f64,
    /// The mean yaw rate commanded over the window (rad/s).
    pub commanded: f64,
    /// The robot's yaw rate over the window, from its reported heading.
    pub measured: f64,
    /// The model's at τ̂, times the fitted gain.
    pub fitted: f64,
}

/// The lag fitted, with its spread.
#[derive(Debug, Clone, PartialEq)]
pub struct LagFit {
    /// τ̂ estimated (s).
    pub tau_hat_s: f64,
    /// The standard deviation of the half-cycles' estimates (s).
    pub spread_s: f64,
    /// The standard error of τ̂: spread / √(half-cycles).
    pub standard_error_s: f64,
    /// The value to apply: τ̂ + [`SAFE_SIDE_SE`]·SE, within the parameter's
    /// envelope.
    pub tau_safe_s: f64,
    /// The robot's yaw-rate tracking gain (1: it turns at the rate
    /// commanded).
    pub gain: f64,
    /// R² of the heading increments.
    pub r_squared: f64,
    /// Windows compared.
    pub windows: usize,
    /// Reversals of the command.
    pub reversals: usize,
    /// The drive's length (s).
    pub duration_s: f64,
    /// The half-cycles' estimates.
    pub segments: Vec<LagSegment>,
    /// Measured and fitted yaw rate, window by window.
    pub curve: Vec<LagCurvePoint>,
}

/// Why no lag could be measured.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum LagFitError {
    /// Shorter than [`MIN_DURATION_S`].
    #[error("the drive lasted {seconds:.1} s: the lag fit needs at least 4 s")]
    TooShort {
        /// Its length (s).
        seconds: f64,
    },
    /// Fewer than [`MIN_REVERSALS`] reversals.
    #[error(
        "the command reversed {reversals} times: the lag fit needs at least 4 (turn back and forth at ±0.1 rad/s or more)"
    )]
    NotExcited {
        /// Reversals found.
        reversals: usize,
    },
    /// The robot did not follow the command.
    #[error(
        "the robot turned at {gain:.2} times the rate commanded (0.5–2 needed): it did not follow the drive (standing, shadow mode, or no HighState)"
    )]
    NoResponse {
        /// Its tracking gain.
        gain: f64,
    },
    /// The best τ lies at the grid's end.
    #[error("the lag is outside what the fit measures (4 ms to 1 s): best {tau_s:.3} s")]
    OutOfRange {
        /// The grid's best τ (s).
        tau_s: f64,
    },
    /// The first-order lag explains too little.
    #[error(
        "the lag model explains R² = {r_squared:.3} of the robot's turning (at least 0.9 needed): the drive was disturbed, or the robot is no first-order lag"
    )]
    PoorFit {
        /// R² at the best τ.
        r_squared: f64,
    },
    /// Too few half-cycles could be fitted alone for a spread.
    #[error("only {segments} half-cycles could be fitted alone: the spread needs 3")]
    TooFewSegments {
        /// Half-cycles fitted.
        segments: usize,
    },
}

fn tau_grid() -> Vec<f64> {
    let mut taus = Vec::new();
    let mut tau = TAU_MIN_S;
    while tau <= TAU_MAX_S * (1.0 + 1e-9) {
        taus.push(tau);
        tau *= GRID_RATIO;
    }
    taus
}

/// Σy², Σy, n and each candidate's Σyŷ, Σŷ² over a set of windows.
#[derive(Debug, Clone)]
struct Sums {
    syy: f64,
    sy: f64,
    n: usize,
    syh: Vec<f64>,
    shh: Vec<f64>,
}

impl Sums {
    fn new(candidates: usize) -> Self {
        Self {
            syy: 0.0,
            sy: 0.0,
            n: 0,
            syh: vec![0.0; candidates],
            shh: vec![0.0; candidates],
        }
    }

    fn add(&mut self, y: f64, y_hat: &[f64]) {
        self.syy += y * y;
        self.sy += y;
        self.n += 1;
        for ((syh, shh), h) in self.syh.iter_mut().zip(&mut self.shh).zip(y_hat) {
            *syh += y * h;
            *shh += h * h;
        }
    }

    /// The residual of candidate `i` with its best gain.
    fn residual(&self, i: usize) -> f64 {
        if self.shh[i] > 0.0 {
            self.syy - self.syh[i] * self.syh[i] / self.shh[i]
        } else {
            self.syy
        }
    }

    /// The grid index of the least residual, and the τ refined by a
    /// parabola in log τ through it and its neighbours; `None` at an end.
    fn best(&self, taus: &[f64]) -> (usize, Option<f64>) {
        let i = (0..taus.len())
            .min_by(|&a, &b| self.residual(a).total_cmp(&self.residual(b)))
            .unwrap_or(0);
        if i == 0 || i + 1 >= taus.len() {
            return (i, None);
        }
        let (r0, r1, r2) = (self.residual(i - 1), self.residual(i), self.residual(i + 1));
        let curvature = r0 - 2.0 * r1 + r2;
        let shift = if curvature > 0.0 {
            (0.5 * (r0 - r2) / curvature).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        (i, Some(taus[i] * GRID_RATIO.powf(shift)))
    }
}

/// An open window: where the robot's and each model's heading stood.
#[derive(Debug, Clone)]
struct Window {
    robot0: f64,
    model0: Vec<f64>,
    elapsed_s: f64,
    cmd_integral: f64,
    valid: bool,
}

/// The fit in one pass over the ticks (one candidate model per τ).
#[derive(Debug, Clone)]
struct Pass {
    taus: Vec<f64>,
    models: Vec<BapPredictor>,
    window: Option<Window>,
    all: Sums,
    segments: Vec<(f64, f64, Sums)>,
    sign: i8,
    reversals: usize,
    heading: Option<(f64, f64)>,
    t_s: f64,
    since_gap_s: f64,
    last_cmd: f64,
    /// With one candidate: each window's (t, command, measured, model).
    trace: Option<Vec<[f64; 4]>>,
}

impl Pass {
    fn new(taus: Vec<f64>, trace: bool) -> Self {
        let n = taus.len();
        Self {
            models: vec![BapPredictor::default(); n],
            taus,
            window: None,
            all: Sums::new(n),
            segments: vec![(0.0, 0.0, Sums::new(n))],
            sign: 0,
            reversals: 0,
            heading: None,
            t_s: 0.0,
            since_gap_s: f64::INFINITY,
            last_cmd: 0.0,
            trace: trace.then(Vec::new),
        }
    }

    fn push(&mut self, t: &LagTick) {
        if t.gap {
            self.window = None;
            self.since_gap_s = 0.0;
        }
        // The heading, unwrapped across the IMU's ±π.
        let heading = match self.heading {
            None => t.heading_rad,
            Some((raw, unwrapped)) => {
                let d = t.heading_rad - raw;
                unwrapped + d.sin().atan2(d.cos())
            }
        };
        self.heading = Some((t.heading_rad, heading));
        let due = self
            .window
            .as_ref()
            .is_some_and(|w| w.elapsed_s >= WINDOW_S - 1e-9);
        if due && let Some(w) = self.window.take() {
            self.close(&w, heading);
        }
        if self.window.is_none() {
            self.window = Some(Window {
                robot0: heading,
                model0: self.models.iter().map(|m| m.theta_lag).collect(),
                elapsed_s: 0.0,
                cmd_integral: 0.0,
                valid: self.since_gap_s >= SETTLE_AFTER_GAP_S,
            });
        }
        let cmd = if t.gap { self.last_cmd } else { t.omega_cmd };
        for (m, &tau_hat) in self.models.iter_mut().zip(&self.taus) {
            let gains = PredictorGains {
                s_hat: 1.0,
                b_hat: 0.0,
                tau_hat,
            };
            m.follow_command(cmd, t.dt_s, &gains);
        }
        if let Some(w) = &mut self.window {
            w.elapsed_s += t.dt_s;
            w.cmd_integral += cmd * t.dt_s;
        }
        self.reversal(cmd);
        self.last_cmd = t.omega_cmd;
        self.t_s += t.dt_s;
        self.since_gap_s += t.dt_s;
    }

    /// A reversal (with hysteresis) starts a new half-cycle.
    fn reversal(&mut self, cmd: f64) {
        let sign = if cmd >= REVERSAL_RAD_PER_S {
            1
        } else if cmd <= -REVERSAL_RAD_PER_S {
            -1
        } else {
            self.sign
        };
        if sign != self.sign {
            if self.sign != 0 {
                self.reversals += 1;
                let n = self.taus.len();
                self.segments.push((self.t_s, self.t_s, Sums::new(n)));
            }
            self.sign = sign;
        }
    }

    fn close(&mut self, w: &Window, heading: f64) {
        if !w.valid {
            return;
        }
        let y = heading - w.robot0;
        let y_hat: Vec<f64> = self
            .models
            .iter()
            .zip(&w.model0)
            .map(|(m, m0)| m.theta_lag - m0)
            .collect();
        self.all.add(y, &y_hat);
        if let Some((_, end, seg)) = self.segments.last_mut() {
            seg.add(y, &y_hat);
            *end = self.t_s;
        }
        if let Some(trace) = &mut self.trace {
            let dt = w.elapsed_s;
            trace.push([self.t_s, w.cmd_integral / dt, y / dt, y_hat[0] / dt]);
        }
    }
}

/// Measures τ̂ from `ticks` (see the module docs).
///
/// # Errors
/// A drive too short, without enough reversals, one the robot did not
/// follow, a lag out of range, or one the model explains too little.
pub fn fit_lag(ticks: &[LagTick]) -> Result<LagFit, LagFitError> {
    let taus = tau_grid();
    let mut pass = Pass::new(taus.clone(), false);
    ticks.iter().for_each(|t| pass.push(t));
    let duration_s = pass.t_s;
    if duration_s < MIN_DURATION_S || pass.all.n < 2 {
        return Err(LagFitError::TooShort {
            seconds: duration_s,
        });
    }
    if pass.reversals < MIN_REVERSALS {
        return Err(LagFitError::NotExcited {
            reversals: pass.reversals,
        });
    }
    let all = &pass.all;
    let (i, refined) = all.best(&taus);
    let gain = if all.shh[i] > 0.0 {
        all.syh[i] / all.shh[i]
    } else {
        0.0
    };
    if !(GAIN_RANGE.0..=GAIN_RANGE.1).contains(&gain) {
        return Err(LagFitError::NoResponse { gain });
    }
    let tau_hat_s = refined.ok_or(LagFitError::OutOfRange { tau_s: taus[i] })?;
    #[allow(clippy::cast_precision_loss)] // windows ≪ 2^52
    let variance = all.syy - all.sy * all.sy / all.n as f64;
    let r_squared = if variance > 0.0 {
        1.0 - all.residual(i) / variance
    } else {
        0.0
    };
    if r_squared.is_nan() || r_squared < MIN_R_SQUARED {
        return Err(LagFitError::PoorFit { r_squared });
    }
    let segments: Vec<LagSegment> = pass
        .segments
        .iter()
        .filter(|(_, _, s)| s.n >= MIN_SEGMENT_WINDOWS)
        .filter_map(|(start_s, end_s, s)| {
            s.best(&taus).1.map(|tau_s| LagSegment {
                start_s: *start_s,
                end_s: *end_s,
                tau_s,
            })
        })
        .collect();
    if segments.len() < 3 {
        return Err(LagFitError::TooFewSegments {
            segments: segments.len(),
        });
    }
    #[allow(clippy::cast_precision_loss)] // half-cycles ≪ 2^52
    let n = segments.len() as f64;
    let mean = segments.iter().map(|s| s.tau_s).sum::<f64>() / n;
    let spread_s = (segments
        .iter()
        .map(|s| (s.tau_s - mean).powi(2))
        .sum::<f64>()
        / (n - 1.0))
        .sqrt();
    let standard_error_s = spread_s / n.sqrt();
    let tau_safe_s = safe_tau(tau_hat_s + SAFE_SIDE_SE * standard_error_s);
    Ok(LagFit {
        tau_hat_s,
        spread_s,
        standard_error_s,
        tau_safe_s,
        gain,
        r_squared,
        windows: all.n,
        reversals: pass.reversals,
        duration_s,
        segments,
        curve: curve(ticks, tau_hat_s, gain),
    })
}

/// `tau` kept in the `tau_hat` parameter's envelope.
fn safe_tau(tau: f64) -> f64 {
    match crate::params::numeric_param("tau_hat") {
        Some(p) => tau.clamp(p.min, p.max),
        None => tau,
    }
}

/// The fitted-versus-measured curve at τ̂ (a second pass, one model).
fn curve(ticks: &[LagTick], tau_hat_s: f64, gain: f64) -> Vec<LagCurvePoint> {
    let mut pass = Pass::new(vec![tau_hat_s], true);
    ticks.iter().for_each(|t| pass.push(t));
    let trace = pass.trace.unwrap_or_default();
    let stride = trace.len().div_ceil(MAX_CURVE_POINTS).max(1);
    trace
        .iter()
        .step_by(stride)
        .map(|&[t_s, commanded, measured, model]| LagCurvePoint {
            t_s,
            commanded,
            measured,
            fitted: gain * model,
        })
        .collect()
}

#[cfg(test)]
#[path = "lag_fit_tests.rs"]
mod tests;
