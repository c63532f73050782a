//! The plausibility gate as the MIGHTY reader thread runs it (DESIGN §8):
//! the pure `PlausibilityGate` judges every parsed line, the verdict
//! travels with the sample to the control thread (in the seqlock), and the
//! gate's counters are copied into relaxed atomics here for
//! `GET /api/state` (`hardware.sensor.plausibility`). No lock and no
//! allocation on the reader's side; the API side builds its report.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;
use tandem_core::mighty::plausibility::{
    GateCounts, PlausibilityConfig, RejectReason, Rejection, SampleField, Verdict,
};
use tandem_core::protocol::schemars::{self, JsonSchema};

const REASONS: usize = RejectReason::ALL.len();
const FIELDS: usize = SampleField::ALL.len();
/// `last` when nothing was rejected yet.
const NO_REJECTION: u64 = u64::MAX;

/// The counters, shared by the reader thread (writer) and the API.
#[derive(Debug)]
pub struct GateBoard {
    limits: PlausibilityConfig,
    accepted: AtomicU64,
    confirmed: AtomicU64,
    halts: AtomicU64,
    consecutive: AtomicU64,
    last: AtomicU64,
    by_reason: [AtomicU64; REASONS],
    by_field: [AtomicU64; FIELDS],
}

/// `hardware.sensor.plausibility` in `GET /api/state`.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct PlausibilityReport {
    /// Samples the controller could use.
    pub accepted: u64,
    /// Of those, accepted because they confirmed a step or a ramp.
    pub confirmed: u64,
    /// Samples rejected (the loop held zero while each was the latest).
    pub rejected: u64,
    /// Rejected per rule: `non_finite`, `range`, `force_bound`, `jump`.
    pub by_reason: BTreeMap<&'static str, u64>,
    /// Rejected per value (`p1`…`p4`, `p_v`, `f1`…`f4`, `f_x`, `f_y`,
    /// `tau_z`); only those rejected at least once.
    pub by_field: BTreeMap<&'static str, u64>,
    /// Runs of rejections long enough to halt the loop.
    pub halts: u64,
    /// Rejected samples in a row now.
    pub consecutive: u64,
    /// The latest rejection.
    pub last: Option<Rejection>,
    /// The limits in force (`[go1.plausibility]`).
    pub limits: PlausibilityConfig,
}

fn pack(r: Option<Rejection>) -> u64 {
    r.map_or(NO_REJECTION, |r| {
        (r.reason.index() as u64) << 8 | r.field.index() as u64
    })
}

fn unpack(word: u64) -> Option<Rejection> {
    let reason = *RejectReason::ALL.get(usize::try_from(word >> 8).ok()?)?;
    let field = *SampleField::ALL.get(usize::try_from(word & 0xFF).ok()?)?;
    Some(Rejection { reason, field })
}

/// The verdict as one seqlock word: 0 accepted, else the kind (1
/// rejected, 2 implausible) above the packed rejection.
pub(crate) fn pack_verdict(v: Verdict) -> u64 {
    match v {
        Verdict::Accepted => 0,
        Verdict::Rejected(r) => 1 << 16 | pack(Some(r)),
        Verdict::Implausible(r) => 2 << 16 | pack(Some(r)),
    }
}

/// The inverse of [`pack_verdict`]; a word it cannot have written reads
/// as implausible, never as accepted.
pub(crate) fn unpack_verdict(word: u64) -> Verdict {
    const GARBLED: Rejection = Rejection {
        reason: RejectReason::NonFinite,
        field: SampleField::P1,
    };
    let rejection = unpack(word & 0xFFFF).unwrap_or(GARBLED);
    match word >> 16 {
        0 if word == 0 => Verdict::Accepted,
        1 => Verdict::Rejected(rejection),
        _ => Verdict::Implausible(rejection),
    }
}

impl GateBoard {
    /// A board for a gate with these limits, all counters zero.
    #[must_use]
    pub fn new(limits: PlausibilityConfig) -> Arc<Self> {
        Arc::new(Self {
            limits,
            accepted: AtomicU64::new(0),
            confirmed: AtomicU64::new(0),
            halts: AtomicU64::new(0),
            consecutive: AtomicU64::new(0),
            last: AtomicU64::new(NO_REJECTION),
            by_reason: std::array::from_fn(|_| AtomicU64::new(0)),
            by_field: std::array::from_fn(|_| AtomicU64::new(0)),
        })
    }

    /// Reader thread: the gate's counters after a line.
    pub fn store(&self, c: &GateCounts) {
        let put = |a: &AtomicU64, v: u64| a.store(v, Ordering::Relaxed);
        put(&self.accepted, c.accepted);
        put(&self.confirmed, c.confirmed);
        put(&self.halts, c.halts);
        put(&self.consecutive, u64::from(c.consecutive));
        put(&self.last, pack(c.last));
        for (a, v) in self.by_reason.iter().zip(c.by_reason) {
            put(a, v);
        }
        for (a, v) in self.by_field.iter().zip(c.by_field) {
            put(a, v);
        }
    }

    /// API: a snapshot (the figures may mix two adjacent lines).
    #[must_use]
    pub fn report(&self) -> PlausibilityReport {
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed);
        let by_reason: BTreeMap<_, _> = RejectReason::ALL
            .iter()
            .zip(&self.by_reason)
            .map(|(r, a)| (r.as_str(), load(a)))
            .collect();
        let by_field = SampleField::ALL
            .iter()
            .zip(&self.by_field)
            .map(|(f, a)| (f.as_str(), load(a)))
            .filter(|(_, n)| *n > 0)
            .collect();
        PlausibilityReport {
            accepted: load(&self.accepted),
            confirmed: load(&self.confirmed),
            rejected: by_reason.values().sum(),
            by_reason,
            by_field,
            halts: load(&self.halts),
            consecutive: load(&self.consecutive),
            last: unpack(load(&self.last)),
            limits: self.limits,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::mighty::plausibility::PlausibilityGate;
    use tandem_core::mighty::{Calibration, Pressures, WrenchMap};

    #[test]
    fn the_report_shows_what_the_gate_counted() {
        let mut gate = PlausibilityGate::new(PlausibilityConfig::default()).expect("valid");
        let board = GateBoard::new(*gate.config());
        let empty = board.report();
        assert_eq!((empty.accepted, empty.rejected, empty.last), (0, 0, None));
        assert_eq!(empty.by_reason["jump"], 0);
        let cal = Calibration::default();
        let rest = Pressures {
            chambers: std::array::from_fn(|i| cal.a[i] * 300.0 + cal.b[i]),
            vacuum: 300.0,
        };
        let mut bad = rest;
        bad.chambers[2] = 116.31;
        for p in [rest, bad, rest] {
            let f = cal.chamber_forces(&p);
            gate.check(&p, &f, &WrenchMap::default().apply(&f));
            board.store(gate.counts());
        }
        let r = board.report();
        assert_eq!((r.accepted, r.rejected, r.consecutive), (2, 1, 0));
        assert_eq!(r.by_reason["range"], 1);
        assert_eq!(r.by_field.get("p3"), Some(&1));
        assert_eq!(r.by_field.len(), 1, "only fields with rejections");
        assert_eq!(
            r.last,
            Some(Rejection {
                reason: RejectReason::Range,
                field: SampleField::P3
            })
        );
        let json = serde_json::to_value(&r).expect("ser");
        assert_eq!(json["last"]["reason"], "range");
        assert_eq!(json["last"]["field"], "p3");
        assert_eq!(json["limits"]["force_jump_n"], 5.0);
        for r in RejectReason::ALL {
            for f in SampleField::ALL {
                let one = Rejection {
                    reason: r,
                    field: f,
                };
                assert_eq!(unpack(pack(Some(one))), Some(one));
            }
        }
        assert_eq!(unpack(pack(None)), None);
        let one = Rejection {
            reason: RejectReason::Jump,
            field: SampleField::TauZ,
        };
        for v in [
            Verdict::Accepted,
            Verdict::Rejected(one),
            Verdict::Implausible(one),
        ] {
            assert_eq!(unpack_verdict(pack_verdict(v)), v);
        }
        assert!(!unpack_verdict(u64::MAX).is_accepted());
        assert!(!unpack_verdict(7).is_accepted());
    }
}
