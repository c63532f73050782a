//! Playing a trial under review and aligning trial B with A: the playhead
//! moves by app time × speed, a scrub sets it, B's offset comes from the
//! trials' starts or from an event of A and the same kind of event of B.

use crate::model::review::{LoadedTrial, MarkerKind, Review};

/// The playback speeds offered (× real time).
pub const SPEEDS: [f64; 5] = [0.25, 0.5, 1.0, 2.0, 4.0];

/// How trial B is aligned with trial A.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Their first records coincide.
    Start,
    /// A's marker number `.0` (an index into its markers) coincides with
    /// the event of the same kind in B (the one of the same rank among
    /// B's events of that kind, else B's last of that kind).
    Event(usize),
}

impl Review {
    /// Starts or pauses playback; playing from the end starts over.
    pub fn set_playing(&mut self, playing: bool) {
        if playing && self.playhead_s >= self.a.end_s() {
            self.playhead_s = self.a.start_s();
        }
        self.playing = playing;
        self.last_advance_s = None;
    }

    /// Moves the playhead by the app time since the last call × the speed
    /// (the first call after play only notes the time); stops at the end.
    pub fn advance(&mut self, now_s: f64) {
        if !self.playing {
            self.last_advance_s = None;
            return;
        }
        if let Some(last) = self.last_advance_s {
            let elapsed = (now_s - last).max(0.0);
            self.playhead_s += elapsed * self.speed;
            if self.playhead_s >= self.a.end_s() {
                self.playhead_s = self.a.end_s();
                self.playing = false;
            }
        }
        self.last_advance_s = Some(now_s);
    }

    /// Sets the playhead (clamped to the trial).
    pub fn scrub(&mut self, t: f64) {
        self.playhead_s = t.clamp(self.a.start_s(), self.a.end_s().max(self.a.start_s()));
    }

    /// Overlays `b`, aligned as before (at the start when that fails).
    pub fn set_b(&mut self, b: LoadedTrial) {
        self.b = Some(b);
        if self.realign(self.align).is_err() {
            let _ = self.realign(Align::Start);
        }
    }

    /// Drops B.
    pub fn clear_b(&mut self) {
        self.b = None;
        self.b_offset_s = 0.0;
        self.note = None;
    }

    /// Aligns B with A as `align` says and keeps the choice; on failure
    /// (no such event in B) the offset stays and `note` says why.
    ///
    /// # Errors
    /// Why it could not be aligned, in words.
    pub fn realign(&mut self, align: Align) -> Result<(), String> {
        let result = self.offset_for(align);
        match &result {
            Ok(offset) => {
                self.b_offset_s = *offset;
                self.align = align;
                self.note = None;
            }
            Err(why) => self.note = Some(why.clone()),
        }
        result.map(drop)
    }

    /// The offset added to B's times for `align`.
    fn offset_for(&self, align: Align) -> Result<f64, String> {
        let b = self.b.as_ref().ok_or("no trial B to align")?;
        match align {
            Align::Start => Ok(self.a.start_s() - b.start_s()),
            Align::Event(i) => {
                let m = self.a.markers.get(i).ok_or("no such event in A")?;
                let rank = self.a.markers[..i]
                    .iter()
                    .filter(|o| o.kind == m.kind)
                    .count();
                let same: Vec<f64> = b
                    .markers
                    .iter()
                    .filter(|o| o.kind == m.kind)
                    .map(|o| o.t)
                    .collect();
                let t_b = same
                    .get(rank)
                    .or(same.last())
                    .ok_or_else(|| format!("{} has no {} event", b.name, kind_name(m.kind)))?;
                Ok(m.t - t_b)
            }
        }
    }
}

/// A marker kind in words.
#[must_use]
pub fn kind_name(kind: MarkerKind) -> &'static str {
    match kind {
        MarkerKind::Param => "parameter",
        MarkerKind::Estop => "e-stop",
        MarkerKind::Detach => "detachment",
        MarkerKind::Mode => "mode",
        MarkerKind::Other => "other",
    }
}

#[cfg(test)]
// Exact on purpose: grid times and written values read back bit for bit.
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use crate::model::review::Marker;
    use crate::model::telemetry::TickRecord;

    fn trial(name: &str, t0: f64, n: usize, marks: &[(f64, MarkerKind)]) -> LoadedTrial {
        let records = (0..n)
            .map(|k| TickRecord {
                t: t0 + k as f64 * 0.01,
                ..TickRecord::default()
            })
            .collect();
        let markers = marks
            .iter()
            .map(|&(t, kind)| Marker {
                t,
                kind,
                label: String::new(),
            })
            .collect();
        LoadedTrial::new(name, records, markers)
    }

    #[test]
    fn the_playhead_moves_at_the_speed_and_stops_at_the_end() {
        let mut r = Review::new(trial("a", 0.0, 201, &[]));
        r.speed = 2.0;
        r.set_playing(true);
        r.advance(10.0);
        assert_eq!(r.playhead_s, 0.0, "the first frame only notes the time");
        r.advance(10.5);
        assert!((r.playhead_s - 1.0).abs() < 1e-12, "{}", r.playhead_s);
        r.advance(20.0);
        assert!((r.playhead_s - 2.0).abs() < 1e-12 && !r.playing);
        r.set_playing(true);
        assert_eq!(r.playhead_s, 0.0, "play at the end starts over");
        r.scrub(-5.0);
        assert_eq!(r.playhead_s, 0.0);
        r.scrub(1.234);
        assert_eq!(r.playhead_s, 1.234);
    }

    #[test]
    fn b_aligns_at_the_start_or_at_the_same_kind_of_event() {
        use MarkerKind::{Detach, Estop, Param};
        let a = trial("a", 0.0, 500, &[(1.0, Param), (2.0, Estop), (3.0, Param)]);
        let b = trial(
            "b",
            10.0,
            500,
            &[(11.0, Param), (12.5, Param), (13.5, Estop)],
        );
        let mut r = Review::new(a);
        r.set_b(b);
        assert_eq!(r.b_offset_s, -10.0, "starts coincide");
        r.realign(Align::Event(1)).expect("an e-stop in both");
        assert!((r.b_offset_s - (2.0 - 13.5)).abs() < 1e-12);
        r.realign(Align::Event(2))
            .expect("the second parameter change");
        assert!((r.b_offset_s - (3.0 - 12.5)).abs() < 1e-12);
        // B has no detachment: the offset stays, the note says why.
        let mut a = trial("a", 0.0, 10, &[(0.05, Detach)]);
        a.name = "a".into();
        let mut r2 = Review::new(a);
        r2.set_b(trial("b", 0.0, 10, &[]));
        let e = r2.realign(Align::Event(0)).expect_err("no detachment in b");
        assert_eq!(e, "b has no detachment event");
        assert_eq!(r2.note.as_deref(), Some(e.as_str()));
        assert_eq!(r2.align, Align::Start);
        r2.clear_b();
        assert!(r2.b.is_none() && r2.note.is_none());
    }
}
