//! The plotted history: one shared time ring and one [`MinMaxRing`] per
//! signal, filled from tick records at the full control rate.

use super::ring::{MinMaxRing, Span, TimeRing};
use super::telemetry::TickRecord;

/// Every plotted signal, in the order of [`Signal::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Chamber force f_1 (N).
    F1,
    /// Chamber force f_2 (N).
    F2,
    /// Chamber force f_3 (N).
    F3,
    /// Chamber force f_4 (N).
    F4,
    /// Barrier margin f_m (N).
    FM,
    /// BAP torque F_v,z (N·m).
    FV,
    /// −∂W/∂f_m, the barrier's push before the μ·∂f/∂θ projection.
    NegDwDfm,
    /// Damping factor ζ.
    Zeta,
    /// Positive power P⁺ = max(0, P) (W).
    PowerPos,
    /// Cumulative energy E (J).
    Energy,
    /// Commanded v_x (m/s).
    Vx,
    /// Commanded v_y (m/s).
    Vy,
    /// Commanded yaw rate ω (rad/s).
    Omega,
    /// Hand force u_h,x in {B} (N).
    HandFx,
    /// Hand force u_h,y in {B} (N).
    HandFy,
    /// Hand moment u_h,τ (N·m).
    HandTau,
    /// Controller pose x (m): the pose the controller integrates from its
    /// commands (`pose`), not the robot's reported one.
    PoseX,
    /// Controller pose y (m).
    PoseY,
    /// Controller pose θ (rad).
    PoseTheta,
    /// Barrier potential W (J).
    W,
    /// ∂W/∂f_m, as the controller computes it (the sign the paper writes).
    DwDfm,
}

impl Signal {
    /// All signals, in storage order.
    pub const ALL: [Self; 21] = [
        Self::F1,
        Self::F2,
        Self::F3,
        Self::F4,
        Self::FM,
        Self::FV,
        Self::NegDwDfm,
        Self::Zeta,
        Self::PowerPos,
        Self::Energy,
        Self::Vx,
        Self::Vy,
        Self::Omega,
        Self::HandFx,
        Self::HandFy,
        Self::HandTau,
        Self::PoseX,
        Self::PoseY,
        Self::PoseTheta,
        Self::W,
        Self::DwDfm,
    ];

    /// Position in [`Self::ALL`] and in a [`History`] built by
    /// [`History::for_telemetry`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The legend name.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Self::F1 => "f_1",
            Self::F2 => "f_2",
            Self::F3 => "f_3",
            Self::F4 => "f_4",
            Self::FM => "f_m",
            Self::FV => "F_v",
            Self::NegDwDfm => "−∂W/∂f_m",
            Self::Zeta => "ζ",
            Self::PowerPos => "P+",
            Self::Energy => "E",
            Self::Vx => "v_x",
            Self::Vy => "v_y",
            Self::Omega => "ω",
            Self::HandFx => "u_h,x",
            Self::HandFy => "u_h,y",
            Self::HandTau => "τ",
            Self::PoseX => "x",
            Self::PoseY => "y",
            Self::PoseTheta => "θ",
            Self::W => "W",
            Self::DwDfm => "∂W/∂f_m",
        }
    }

    /// The unit, for exported column names (`""` when dimensionless).
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Self::F1 | Self::F2 | Self::F3 | Self::F4 | Self::FM => "N",
            Self::HandFx | Self::HandFy => "N",
            Self::FV | Self::HandTau => "N·m",
            Self::NegDwDfm | Self::DwDfm => "J/N",
            Self::Zeta => "",
            Self::PowerPos => "W",
            Self::Energy | Self::W => "J",
            Self::Vx | Self::Vy => "m/s",
            Self::Omega => "rad/s",
            Self::PoseX | Self::PoseY => "m",
            Self::PoseTheta => "rad",
        }
    }

    /// The value of this signal in one record (f32 is plenty on screen).
    #[must_use]
    pub fn of(self, r: &TickRecord) -> f32 {
        let v = match self {
            Self::F1 => r.f[0],
            Self::F2 => r.f[1],
            Self::F3 => r.f[2],
            Self::F4 => r.f[3],
            Self::FM => r.f_m,
            Self::FV => r.f_v,
            Self::NegDwDfm => -r.dw_dfm,
            Self::Zeta => r.zeta,
            Self::PowerPos => r.power.max(0.0),
            Self::Energy => r.energy,
            Self::Vx => r.v[0],
            Self::Vy => r.v[1],
            Self::Omega => r.v[2],
            Self::HandFx => r.u_h[0],
            Self::HandFy => r.u_h[1],
            Self::HandTau => r.u_h[2],
            Self::PoseX => r.pose[0],
            Self::PoseY => r.pose[1],
            Self::PoseTheta => r.pose[2],
            Self::W => r.w,
            Self::DwDfm => r.dw_dfm,
        };
        v as f32
    }
}

/// Ring-buffered history of several signals sampled at common times.
#[derive(Debug, Clone)]
pub struct History {
    times: TimeRing,
    series: Vec<MinMaxRing>,
}

impl History {
    /// Room for `capacity` samples (rounded up to a power of two) of
    /// `signals` signals.
    #[must_use]
    pub fn new(signals: usize, capacity: usize) -> Self {
        Self {
            times: TimeRing::new(capacity),
            series: (0..signals).map(|_| MinMaxRing::new(capacity)).collect(),
        }
    }

    /// A history of every [`Signal`] holding at least `seconds` at the
    /// control period `dt_s`.
    #[must_use]
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss
    )]
    pub fn for_telemetry(seconds: f64, dt_s: f64) -> Self {
        let samples = (seconds / dt_s).ceil().clamp(2.0, (1u64 << 30) as f64) as usize;
        Self::new(Signal::ALL.len(), samples)
    }

    /// Appends one row: its time and one value per signal. A time earlier
    /// than the newest one means a new run (the server restarted or was
    /// reset): the history is cleared first so times stay sorted.
    pub fn push_row(&mut self, time_s: f64, values: impl IntoIterator<Item = f32>) {
        if self.times.last().is_some_and(|last| time_s < last) {
            self.clear();
        }
        self.times.push(time_s);
        for (ring, v) in self.series.iter_mut().zip(values) {
            ring.push(v);
        }
    }

    /// Appends a tick record (every [`Signal`]).
    pub fn push_record(&mut self, r: &TickRecord) {
        self.push_row(r.t, Signal::ALL.iter().map(|s| s.of(r)));
    }

    /// Forgets all samples.
    pub fn clear(&mut self) {
        self.times.clear();
        for ring in &mut self.series {
            ring.clear();
        }
    }

    /// The shared time ring.
    #[must_use]
    pub fn times(&self) -> &TimeRing {
        &self.times
    }

    /// The ring of signal `index`.
    #[must_use]
    pub fn series(&self, index: usize) -> &MinMaxRing {
        &self.series[index]
    }

    /// How many signals there are.
    #[must_use]
    pub fn signal_count(&self) -> usize {
        self.series.len()
    }

    /// Indices held.
    #[must_use]
    pub fn span(&self) -> Span {
        self.times.span()
    }

    /// Times of the oldest and newest samples held.
    #[must_use]
    pub fn time_range(&self) -> Option<(f64, f64)> {
        let span = self.span();
        (!span.is_empty()).then(|| (self.times.at(span.first), self.times.at(span.end - 1)))
    }

    /// The index of the sample nearest to time `t_s` (the earlier one on a
    /// tie), `None` when empty: what the cursor readout shows.
    #[must_use]
    pub fn nearest(&self, t_s: f64) -> Option<u64> {
        let span = self.span();
        if span.is_empty() {
            return None;
        }
        let i = self.times.lower_bound(t_s).clamp(span.first, span.end - 1);
        let before = i > span.first && t_s - self.times.at(i - 1) <= self.times.at(i) - t_s;
        Some(if before { i - 1 } else { i })
    }

    /// Seconds of history the rings can hold at the period `dt_s`.
    #[must_use]
    pub fn capacity_secs(&self, dt_s: f64) -> f64 {
        self.times.capacity() as f64 * dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_fill_every_signal_and_time_going_back_clears() {
        let mut h = History::for_telemetry(1.0, 0.002);
        assert_eq!(h.times().capacity(), 512);
        assert!(h.capacity_secs(0.002) >= 1.0);
        for k in 0..10 {
            let r = TickRecord {
                t: f64::from(k) * 0.002,
                f: [1.0, 2.0, 3.0, 4.0],
                power: -1.0,
                dw_dfm: 2.0,
                ..TickRecord::default()
            };
            h.push_record(&r);
        }
        assert_eq!(h.span().len(), 10);
        let pos = h.series(Signal::PowerPos.index()).min_max(0, 10);
        assert_eq!(pos, Some((0.0, 0.0)), "P⁺ clips negative power");
        let neg = h.series(Signal::NegDwDfm.index()).min_max(0, 10);
        assert_eq!(neg, Some((-2.0, -2.0)));
        let raw = h.series(Signal::DwDfm.index()).min_max(0, 10);
        assert_eq!(raw, Some((2.0, 2.0)));
        assert!(Signal::ALL.iter().enumerate().all(|(i, s)| s.index() == i));
        assert!((h.series(Signal::F3.index()).at(4) - 3.0).abs() < 1e-6);
        assert_eq!(h.nearest(0.0049), Some(2), "4.9 ms is nearer 4 ms");
        assert_eq!(h.nearest(0.0051), Some(3));
        assert_eq!(h.nearest(-1.0), Some(0));
        assert_eq!(h.nearest(9.0), Some(9));
        h.push_record(&TickRecord::default());
        assert_eq!(h.span().len(), 1, "a new run starts a new history");
        h.clear();
        assert_eq!(h.nearest(0.0), None);
    }
}
