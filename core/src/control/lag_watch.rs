//! The robot's measured velocity-tracking lag, and the warning when it
//! differs from the τ̂ the predictive barrier assumes.
//!
//! The barrier's lag model (docs/controller.md) is a first-order lag:
//! the robot's yaw rate ω follows the commanded one u with ω̇ = (u − ω)/τ̂.
//! τ̂ is a parameter set by hand; a wrong one (half the true lag) loses the
//! arcs the law would hold. So the loop's records — the command sent and
//! the velocity the robot reports — are fitted online to the same model,
//! per axis, in its integral form: over a segment of [`SEGMENT_TICKS`]
//! ticks, Δv = (1/τ)·∫(u − v) dt, exact for the continuous model whatever
//! the tick's dt, and far less noisy than a derivative of the reported
//! velocity. 1/τ is the forgetting-weighted least-squares slope of Δv on
//! ∫(u − v) dt over the segments in which the command *excites* the axis
//! (the mean |u − v| is above [`EXCITATION`]): a robot standing still, or
//! walking steadily at its command, says nothing about its lag and leaves
//! the fit as it was.
//!
//! What is measured is the lag the controller sees: the robot's own
//! response plus the link's delay both ways and the tick's hold, which is
//! what τ̂ must cover too. Pure and allocation-free: the server runs it on
//! the telemetry pump over every record, a test over a fake robot.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Ticks per segment: 40 ms at 2 ms, short against the lags that matter
/// (≥ 50 ms) so a segment sees the response while it happens, long enough
/// that the reported velocity's noise is small against Δv.
pub const SEGMENT_TICKS: u32 = 20;
/// Forgetting per excited segment: a memory of about 33 segments (1.3 s
/// of excited motion), so a changed robot (another gait, a heavier load)
/// shows within seconds of driving.
pub const FORGETTING: f64 = 0.97;
/// Least mean |u − v| over a segment for it to count, per axis (m/s, m/s,
/// rad/s): above a standing Go1's reported-velocity noise (~0.01).
pub const EXCITATION: [f64; 3] = [0.03, 0.03, 0.05];
/// Excited segments before an axis reports a lag.
pub const MIN_SEGMENTS: u64 = 8;
/// Largest relative standard error of 1/τ for an axis to report a lag.
pub const MAX_RELATIVE_ERROR: f64 = 0.15;
/// A lag surely longer than this (1/τ plus two standard errors below its
/// inverse) is a robot that does not follow its command at all (s).
pub const NOT_TRACKING_LAG_S: f64 = 2.0;
/// A robot state older than this breaks the segment (a link hiccup: the
/// held velocity is not the robot's).
pub const MAX_STATE_AGE_S: f64 = 0.02;
/// The tolerance: a warning when |τ_measured − τ̂| exceeds the larger of
/// this share of τ̂ …
pub const TOLERANCE_RELATIVE: f64 = 0.25;
/// … and this (s): the link's delay and one tick, which the measurement
/// includes and no τ̂ setting needs to match exactly.
pub const TOLERANCE_MIN_S: f64 = 0.02;

/// One tick, as the watch needs it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LagSample {
    /// The tick's dt (s).
    pub dt_s: f64,
    /// The command the robot was sent at the previous tick, in force until
    /// this one ([v_x, v_y, ω], {B}; zero when it was sent the stand).
    pub commanded: [f64; 3],
    /// The velocity the robot reports at this tick ([v_x, v_y, ω], {B}).
    pub reported: [f64; 3],
    /// Age of the robot state (s); `None` before the first.
    pub state_age_s: Option<f64>,
}

/// One axis's least-squares sums.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct AxisFit {
    sxx: f64,
    sxy: f64,
    syy: f64,
    /// Forgetting-weighted count.
    n: f64,
    /// Excited segments since start.
    segments: u64,
}

impl AxisFit {
    fn add(&mut self, x: f64, y: f64) {
        self.sxx = FORGETTING * self.sxx + x * x;
        self.sxy = FORGETTING * self.sxy + x * y;
        self.syy = FORGETTING * self.syy + y * y;
        self.n = FORGETTING * self.n + 1.0;
        self.segments += 1;
    }

    fn estimate(&self) -> LagAxis {
        let mut axis = LagAxis {
            segments: self.segments,
            status: LagStatus::Unexcited,
            lag_s: None,
        };
        if self.segments < MIN_SEGMENTS || self.sxx <= 0.0 {
            return axis;
        }
        // a = 1/τ, its residual variance and standard error.
        let a = self.sxy / self.sxx;
        let rss = (self.syy - a * self.sxy).max(0.0);
        let se = (rss / (self.n - 1.0).max(1.0) / self.sxx).sqrt();
        axis.status = if !(a.is_finite() && se.is_finite()) {
            LagStatus::Uncertain
        } else if a + 2.0 * se < 1.0 / NOT_TRACKING_LAG_S {
            LagStatus::NotTracking
        } else if a <= 0.0 || se > MAX_RELATIVE_ERROR * a {
            LagStatus::Uncertain
        } else {
            axis.lag_s = Some(1.0 / a);
            LagStatus::Measured
        };
        axis
    }
}

/// The segment being summed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Segment {
    /// Reported velocity at its start.
    start: [f64; 3],
    /// ∫(u − v) dt per axis.
    x: [f64; 3],
    /// ∫|u − v| dt per axis.
    x_abs: [f64; 3],
    /// Its length (s).
    time_s: f64,
    ticks: u32,
}

/// The online fit over the loop's ticks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LagWatch {
    axes: [AxisFit; 3],
    segment: Segment,
    /// The previous tick's reported velocity; `None` after a break.
    last: Option<[f64; 3]>,
}

impl LagWatch {
    /// Nothing seen yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one tick. A tick with a missing or old robot state, or a value
    /// that is not finite, breaks the segment (it starts again at the next
    /// good tick); the fit keeps what it had.
    pub fn push(&mut self, s: &LagSample) {
        let fine = s.dt_s.is_finite()
            && s.dt_s > 0.0
            && s.state_age_s.is_some_and(|a| a <= MAX_STATE_AGE_S)
            && s.commanded.iter().chain(&s.reported).all(|x| x.is_finite());
        if !fine {
            self.last = None;
            return;
        }
        let Some(last) = self.last else {
            self.restart(s.reported);
            return;
        };
        let seg = &mut self.segment;
        for (i, (x, x_abs)) in seg.x.iter_mut().zip(&mut seg.x_abs).enumerate() {
            // u held over the tick, v trapezoidal.
            let e = s.commanded[i] - 0.5 * (last[i] + s.reported[i]);
            *x += e * s.dt_s;
            *x_abs += e.abs() * s.dt_s;
        }
        seg.time_s += s.dt_s;
        seg.ticks += 1;
        self.last = Some(s.reported);
        if seg.ticks >= SEGMENT_TICKS {
            let seg = *seg;
            for (i, fit) in self.axes.iter_mut().enumerate() {
                if seg.x_abs[i] >= EXCITATION[i] * seg.time_s {
                    fit.add(seg.x[i], s.reported[i] - seg.start[i]);
                }
            }
            self.restart(s.reported);
        }
    }

    fn restart(&mut self, v: [f64; 3]) {
        self.segment = Segment {
            start: v,
            ..Segment::default()
        };
        self.last = Some(v);
    }

    /// What the fit says now, per axis (x, y, yaw).
    #[must_use]
    pub fn estimate(&self) -> LagEstimate {
        LagEstimate {
            axes: self.axes.map(|a| a.estimate()),
        }
    }
}

/// What one axis's fit says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LagStatus {
    /// Too few segments in which the command excited the axis.
    #[default]
    Unexcited,
    /// Excited, but the fit's spread is too wide to say.
    Uncertain,
    /// The lag is measured.
    Measured,
    /// The robot's velocity does not follow the command: the lag is surely
    /// over [`NOT_TRACKING_LAG_S`] (a robot that does not walk, or moves
    /// the other way).
    NotTracking,
}

/// One axis's measured lag.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct LagAxis {
    /// Excited segments (of 40 ms) since start.
    pub segments: u64,
    /// What the fit says.
    pub status: LagStatus,
    /// The lag τ (s), when `measured`.
    pub lag_s: Option<f64>,
}

/// The fit's answer for the three axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LagEstimate {
    /// v_x, v_y, ω.
    pub axes: [LagAxis; 3],
}

/// Why the measured lag is a warning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum LagWarning {
    /// The robot lags more than τ̂ by over the tolerance: the predictive
    /// barrier predicts too little of the turn it commands (the unsafe
    /// side: a τ̂ at half the lag loses the arcs the law held).
    TauHatTooShort,
    /// The robot lags less than τ̂ by over the tolerance: the barrier acts
    /// earlier than needed (costs comfort, not safety).
    TauHatTooLong,
    /// The robot's yaw rate does not follow the commanded one.
    NotTracking,
}

/// `GET /api/state` → `lag`: the measured lag against τ̂.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct LagReport {
    /// The measured yaw lag (s), what τ̂ models; `null` until measured.
    pub measured_s: Option<f64>,
    /// τ̂ (s) in force.
    pub tau_hat_s: f64,
    /// The tolerance (s): max(25 % of τ̂, 20 ms).
    pub tolerance_s: f64,
    /// Set while the measured lag and τ̂ differ by more than the
    /// tolerance, or the robot does not follow the yaw command.
    pub warning: Option<LagWarning>,
    /// Each axis's fit: v_x, v_y, ω.
    pub axes: [LagAxis; 3],
}

impl LagReport {
    /// Judges `estimate` against `tau_hat_s`: the yaw axis is compared
    /// (the barrier's lag model is the yaw rate's); x and y are reported.
    #[must_use]
    pub fn judge(estimate: &LagEstimate, tau_hat_s: f64) -> Self {
        let yaw = estimate.axes[2];
        let tolerance_s = (TOLERANCE_RELATIVE * tau_hat_s).max(TOLERANCE_MIN_S);
        let warning = match (yaw.status, yaw.lag_s) {
            (LagStatus::NotTracking, _) => Some(LagWarning::NotTracking),
            (LagStatus::Measured, Some(lag)) if lag - tau_hat_s > tolerance_s => {
                Some(LagWarning::TauHatTooShort)
            }
            (LagStatus::Measured, Some(lag)) if tau_hat_s - lag > tolerance_s => {
                Some(LagWarning::TauHatTooLong)
            }
            _ => None,
        };
        Self {
            measured_s: yaw.lag_s,
            tau_hat_s,
            tolerance_s,
            warning,
            axes: estimate.axes,
        }
    }
}

#[cfg(test)]
#[path = "lag_watch_tests.rs"]
mod tests;
