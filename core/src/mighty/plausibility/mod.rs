//! The plausibility gate (DESIGN §8 "Plausibility before control"): every
//! sensor sample is checked before anything of it reaches the controller —
//! non-finite values, raw pressures outside the MIGHTY's range, chamber
//! forces outside physical bounds, and jumps between consecutive samples.
//! A rejected sample makes the loop hold zero; a run of rejections halts
//! it like a stale sensor. Pure and allocation-free: the MIGHTY reader
//! thread runs it once per line, the control thread only reads its verdict.
//!
//! Why a jump limit, and why this one: a digit dropped, doubled or changed
//! in one field of a line yields a *parseable* line whose values may all be
//! in range (`116.31` for `1116.31` gave 417 N and then 1 m/s).
//! With the paper's M_d = 13 kg a force error ΔF held for one 0.1 s sample
//! (10 Hz) moves the admittance state by Δv ≈ ΔF · 0.1 / 13 whatever ζ is
//! (the time constant M/(ζD) is ≥ 0.65 s); Δv ≤ 0.05 m/s needs ΔF ≤ 6.5 N,
//! so |Δf_x|, |Δf_y| (= |ΔΣf| for the MIGHTY) ≤ 5 N by default. In yaw
//! (m_θ = 1.5 kg·m²) Δω ≈ Δτ · 0.1 / 1.5, so |Δτ_z| ≤ 0.5 N·m. The barrier
//! acts only once f_m = h(f) − f_min < f0, i.e. a chamber near −27 N for
//! the paper's f_min = −48 N, f0 = 20 N; the per-chamber limit (10 N) keeps
//! a single line from moving h(f), hence f_m, by more than that.
//!
//! The trade-off: a real force ramp faster than the limit per sample is
//! rejected too. So a sample is also accepted when it agrees (within the
//! limits) with the immediately preceding sample, even one rejected for
//! its jump — two agreeing samples are a real step — or when it continues
//! the straight line through the two preceding samples — a real ramp. A
//! step or a steady ramp thus costs one rejected sample (100 ms of zero);
//! an isolated corrupted line never agrees with its neighbours, so it is
//! always rejected.

use crate::mighty::Pressures;

mod config;
mod verdict;

pub use config::{PlausibilityConfig, PlausibilityConfigError};
pub use verdict::{GateCounts, RejectReason, Rejection, SampleField, Verdict};

/// The values the jump limits compare.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Snapshot {
    vacuum: f64,
    f: [f64; 4],
    u_h: [f64; 3],
}

impl Snapshot {
    /// `2 self − older`: where a straight line through both goes next.
    fn extrapolate(&self, older: &Self) -> Self {
        let line = |a: f64, b: f64| 2.0 * a - b;
        Self {
            vacuum: line(self.vacuum, older.vacuum),
            f: std::array::from_fn(|i| line(self.f[i], older.f[i])),
            u_h: std::array::from_fn(|j| line(self.u_h[j], older.u_h[j])),
        }
    }
}

/// The gate: the limits and the samples the jump rules compare with.
#[derive(Debug, Clone, PartialEq)]
pub struct PlausibilityGate {
    config: PlausibilityConfig,
    last_accepted: Option<Snapshot>,
    /// The immediately preceding sample, if it passed the range and bound
    /// rules (accepted or rejected for its jump).
    previous: Option<Snapshot>,
    /// The one before it, under the same rule.
    before_previous: Option<Snapshot>,
    counts: GateCounts,
}

impl Default for PlausibilityGate {
    /// The default limits (they validate: a test says so).
    fn default() -> Self {
        Self {
            config: PlausibilityConfig::default(),
            last_accepted: None,
            previous: None,
            before_previous: None,
            counts: GateCounts::default(),
        }
    }
}

impl PlausibilityGate {
    /// A gate with validated limits that has seen nothing yet.
    ///
    /// # Errors
    /// The first setting that breaks its rule.
    pub fn new(config: PlausibilityConfig) -> Result<Self, PlausibilityConfigError> {
        config.validate()?;
        Ok(Self {
            config,
            last_accepted: None,
            previous: None,
            before_previous: None,
            counts: GateCounts::default(),
        })
    }

    /// The limits in force.
    #[must_use]
    pub fn config(&self) -> &PlausibilityConfig {
        &self.config
    }

    /// The counters.
    #[must_use]
    pub fn counts(&self) -> &GateCounts {
        &self.counts
    }

    /// Forgets the samples seen (not the counters): after a reconnect the
    /// next sample is judged on range and bounds alone.
    pub fn forget(&mut self) {
        self.last_accepted = None;
        self.previous = None;
        self.before_previous = None;
    }

    /// Judges one sample: its raw pressures, and the chamber forces and
    /// human wrench computed from them. Counts the verdict.
    pub fn check(&mut self, pressures: &Pressures, f: &[f64; 4], u_h: &[f64; 3]) -> Verdict {
        let snapshot = Snapshot {
            vacuum: pressures.vacuum,
            f: *f,
            u_h: *u_h,
        };
        let judged = match self.static_rules(Some(pressures), &snapshot) {
            None => self.jump_rules(&snapshot),
            Some(rejection) => {
                // Out of range: no reference for the next sample either.
                self.previous = None;
                self.before_previous = None;
                Err(rejection)
            }
        };
        self.count(judged, snapshot)
    }

    /// Judges a sample that has no pressures and no line to corrupt — the
    /// simulator's: only the non-finite and force-bound rules apply. (Its
    /// scenarios move like a person, and the arc's yaw ramps would trip
    /// the jump limits now and then.) Counts the verdict.
    pub fn check_forces(&mut self, f: &[f64; 4], u_h: &[f64; 3]) -> Verdict {
        let snapshot = Snapshot {
            vacuum: 0.0,
            f: *f,
            u_h: *u_h,
        };
        let judged = self.static_rules(None, &snapshot).map_or(Ok(false), Err);
        self.count(judged, snapshot)
    }

    /// Judges a sample that carries only the wrench u_h (a force sensor on
    /// ROS 2, no pressures, no chamber forces): the non-finite rule and the
    /// wrench's jump rules, with the same confirmation of a step or a ramp
    /// as a MIGHTY sample. Counts the verdict.
    pub fn check_wrench(&mut self, u_h: &[f64; 3]) -> Verdict {
        let snapshot = Snapshot {
            vacuum: 0.0,
            f: [0.0; 4],
            u_h: *u_h,
        };
        let judged = match self.static_rules(None, &snapshot) {
            None => self.jump_rules(&snapshot),
            Some(rejection) => {
                self.previous = None;
                self.before_previous = None;
                Err(rejection)
            }
        };
        self.count(judged, snapshot)
    }

    /// Books a verdict.
    fn count(&mut self, judged: Result<bool, Rejection>, snapshot: Snapshot) -> Verdict {
        let c = &mut self.counts;
        match judged {
            Ok(confirmed) => {
                c.accepted += 1;
                c.confirmed += u64::from(confirmed);
                c.consecutive = 0;
                self.last_accepted = Some(snapshot);
                Verdict::Accepted
            }
            Err(rejection) => {
                c.by_reason[rejection.reason.index()] += 1;
                c.by_field[rejection.field.index()] += 1;
                c.consecutive = c.consecutive.saturating_add(1);
                c.last = Some(rejection);
                if c.consecutive >= self.config.halt_after_rejections {
                    if c.consecutive == self.config.halt_after_rejections {
                        c.halts += 1;
                    }
                    Verdict::Implausible(rejection)
                } else {
                    Verdict::Rejected(rejection)
                }
            }
        }
    }

    /// Non-finite values, the pressure ranges (when there are pressures)
    /// and the force bound.
    fn static_rules(&self, p: Option<&Pressures>, s: &Snapshot) -> Option<Rejection> {
        let reject = |reason, field| Some(Rejection { reason, field });
        let cfg = &self.config;
        let pressures = p.map_or(&[][..], |p| &p.chambers[..]);
        let vacuum = p.map(|p| p.vacuum);
        let values = pressures
            .iter()
            .zip(SampleField::PRESSURES)
            .chain(vacuum.iter().map(|v| (v, SampleField::PV)))
            .chain(s.f.iter().zip(SampleField::FORCES))
            .chain(s.u_h.iter().zip(SampleField::WRENCH));
        for (x, field) in values {
            if !x.is_finite() {
                return reject(RejectReason::NonFinite, field);
            }
        }
        let chamber_range = cfg.chamber_pressure_min..=cfg.chamber_pressure_max;
        for (x, field) in pressures.iter().zip(SampleField::PRESSURES) {
            if !chamber_range.contains(x) {
                return reject(RejectReason::Range, field);
            }
        }
        if vacuum.is_some_and(|v| !(cfg.vacuum_pressure_min..=cfg.vacuum_pressure_max).contains(&v))
        {
            return reject(RejectReason::Range, SampleField::PV);
        }
        for (x, field) in s.f.iter().zip(SampleField::FORCES) {
            if x.abs() > cfg.chamber_force_max_n {
                return reject(RejectReason::ForceBound, field);
            }
        }
        None
    }

    /// Ok(false): within the limits of the last accepted sample (or the
    /// first); Ok(true): confirmed by the preceding sample(s); Err: a jump.
    fn jump_rules(&mut self, s: &Snapshot) -> Result<bool, Rejection> {
        let previous = self.previous.replace(*s);
        let before_previous = std::mem::replace(&mut self.before_previous, previous);
        let Some(reference) = self.last_accepted else {
            return Ok(false);
        };
        let Some(field) = self.first_jump(s, &reference) else {
            return Ok(false);
        };
        let step = previous.is_some_and(|p| self.first_jump(s, &p).is_none());
        let ramp = match (previous, before_previous) {
            (Some(p), Some(b)) => self.first_jump(s, &p.extrapolate(&b)).is_none(),
            _ => false,
        };
        if step || ramp {
            Ok(true)
        } else {
            Err(Rejection {
                reason: RejectReason::Jump,
                field,
            })
        }
    }

    /// The first value of `s` beyond its jump limit from `reference`.
    fn first_jump(&self, s: &Snapshot, reference: &Snapshot) -> Option<SampleField> {
        let cfg = &self.config;
        let limits = [cfg.force_jump_n, cfg.force_jump_n, cfg.torque_jump_nm];
        let forces =
            s.f.iter()
                .zip(reference.f)
                .zip(SampleField::FORCES)
                .map(|((x, r), field)| (x - r, cfg.chamber_force_jump_n, field));
        let wrench = (0..3).map(|j| {
            (
                s.u_h[j] - reference.u_h[j],
                limits[j],
                SampleField::WRENCH[j],
            )
        });
        let vacuum = std::iter::once((
            s.vacuum - reference.vacuum,
            cfg.vacuum_jump,
            SampleField::PV,
        ));
        // p_v first: a p_v error moves all four forces, name its cause.
        vacuum
            .chain(forces)
            .chain(wrench)
            .find(|(delta, limit, _)| delta.abs() > *limit)
            .map(|(_, _, field)| field)
    }
}

#[cfg(test)]
mod tests;
