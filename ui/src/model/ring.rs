//! Fixed-capacity ring buffers addressed by an absolute sample index, with a
//! min/max pyramid so that the extremes of any index range come out in
//! O(log n) whatever its length.
//!
//! Samples are numbered 0, 1, 2, … as they arrive; the ring keeps the last
//! `capacity` of them (a power of two). Level k of the pyramid holds, for
//! every aligned block of 2^k samples, its minimum and maximum. Because the
//! capacity is a power of two and the blocks are aligned, a new block at
//! level k reuses exactly the slot of the block that leaves the window, so
//! a push costs one update per level and nothing is ever copied.

/// The absolute index range `[first, end)` of the samples a ring still holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Span {
    /// Oldest index still held.
    pub first: u64,
    /// One past the newest index.
    pub end: u64,
}

impl Span {
    /// Number of samples held.
    #[must_use]
    pub fn len(&self) -> u64 {
        self.end - self.first
    }

    /// Whether nothing is held.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.end == self.first
    }
}

/// Rounds a requested number of samples up to a valid ring capacity.
#[must_use]
pub fn capacity_for(samples: usize) -> usize {
    samples.max(2).next_power_of_two()
}

/// Times of the samples (seconds, f64: hours of 2 ms ticks need it), in a
/// ring shared by every signal of a [`crate::model::History`].
#[derive(Debug, Clone)]
pub struct TimeRing {
    times: Vec<f64>,
    mask: u64,
    end: u64,
}

impl TimeRing {
    /// An empty ring holding up to `capacity` samples (rounded up to a power
    /// of two).
    #[must_use]
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity_for(capacity);
        Self {
            times: vec![0.0; capacity],
            mask: capacity as u64 - 1,
            end: 0,
        }
    }

    /// How many samples the ring can hold.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.times.len()
    }

    /// Appends a time; the caller keeps them non-decreasing.
    pub fn push(&mut self, time_s: f64) {
        let slot = self.slot(self.end);
        self.times[slot] = time_s;
        self.end += 1;
    }

    /// The indices still held.
    #[must_use]
    pub fn span(&self) -> Span {
        Span {
            first: self.end.saturating_sub(self.times.len() as u64),
            end: self.end,
        }
    }

    /// The time of sample `index`, which must be inside [`Self::span`].
    #[must_use]
    pub fn at(&self, index: u64) -> f64 {
        self.times[self.slot(index)]
    }

    /// The newest time, if any.
    #[must_use]
    pub fn last(&self) -> Option<f64> {
        (self.end > 0).then(|| self.at(self.end - 1))
    }

    /// The first index (within the span) whose time is ≥ `time_s`, or
    /// `span.end` if none: a binary search, O(log n).
    #[must_use]
    pub fn lower_bound(&self, time_s: f64) -> u64 {
        self.partition_point(|t| t < time_s)
    }

    /// [`Self::lower_bound`] for a time at or after that of index `from`
    /// (within the span): gallops forward from there, so successive edges a
    /// few samples apart cost a few look-ups each.
    #[must_use]
    pub fn lower_bound_from(&self, from: u64, time_s: f64) -> u64 {
        let Span { first, end } = self.span();
        let mut lo = from.clamp(first, end);
        let mut step = 1;
        let mut hi = lo;
        while hi < end && self.at(hi) < time_s {
            lo = hi + 1;
            hi = (hi + step).min(end);
            step *= 2;
        }
        // Now every index < lo is before time_s and hi is at or after it.
        let mut len = hi - lo;
        while len > 0 {
            let half = len / 2;
            let mid = lo + half;
            if self.at(mid) < time_s {
                lo = mid + 1;
                len -= half + 1;
            } else {
                len = half;
            }
        }
        lo
    }

    /// The first index (within the span) whose time is > `time_s`, or
    /// `span.end` if none.
    #[must_use]
    pub fn upper_bound(&self, time_s: f64) -> u64 {
        self.partition_point(|t| t <= time_s)
    }

    /// Forgets every sample (the capacity stays).
    pub fn clear(&mut self) {
        self.end = 0;
    }

    /// The first index of the span where `before` turns false (it must be
    /// true then false along the sorted times).
    fn partition_point(&self, before: impl Fn(f64) -> bool) -> u64 {
        let Span { mut first, end } = self.span();
        let mut len = end - first;
        while len > 0 {
            let half = len / 2;
            let mid = first + half;
            if before(self.at(mid)) {
                first = mid + 1;
                len -= half + 1;
            } else {
                len = half;
            }
        }
        first
    }

    fn slot(&self, index: u64) -> usize {
        // The mask keeps the value below the capacity, a usize.
        usize::try_from(index & self.mask).unwrap_or_default()
    }
}

/// The values of one signal, with its min/max pyramid.
#[derive(Debug, Clone)]
pub struct MinMaxRing {
    values: Vec<f32>,
    /// Per level k ≥ 1: (offset of the level in `mins`/`maxs`, slot mask).
    levels: Vec<(usize, u64)>,
    mins: Vec<f32>,
    maxs: Vec<f32>,
    mask: u64,
    end: u64,
}

impl MinMaxRing {
    /// An empty ring holding up to `capacity` samples (rounded up to a power
    /// of two).
    #[must_use]
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity_for(capacity);
        let mut levels = Vec::new();
        let mut offset = 0;
        let mut blocks = capacity / 2;
        // Stop at two blocks: a block of half the ring is the largest that
        // can lie whole inside the window.
        while blocks >= 2 {
            levels.push((offset, blocks as u64 - 1));
            offset += blocks;
            blocks /= 2;
        }
        Self {
            values: vec![0.0; capacity],
            levels,
            mins: vec![f32::INFINITY; offset],
            maxs: vec![f32::NEG_INFINITY; offset],
            mask: capacity as u64 - 1,
            end: 0,
        }
    }

    /// Appends a value: O(log capacity), no allocation.
    pub fn push(&mut self, value: f32) {
        let index = self.end;
        self.values[to_slot(index, self.mask)] = value;
        for (k, &(offset, mask)) in self.levels.iter().enumerate() {
            let level = k as u32 + 1;
            let slot = offset + to_slot(index >> level, mask);
            if index & ((1u64 << level) - 1) == 0 {
                // First sample of a new block: it replaces the block that
                // left the window.
                self.mins[slot] = value;
                self.maxs[slot] = value;
            } else {
                // f32::min/max ignore a NaN operand, so gaps do not poison
                // the block.
                self.mins[slot] = self.mins[slot].min(value);
                self.maxs[slot] = self.maxs[slot].max(value);
            }
        }
        self.end += 1;
    }

    /// The value of sample `index`, which must be inside the window.
    #[must_use]
    pub fn at(&self, index: u64) -> f32 {
        self.values[to_slot(index, self.mask)]
    }

    /// How many samples have been pushed in all.
    #[must_use]
    pub fn pushed(&self) -> u64 {
        self.end
    }

    /// Minimum and maximum over `[start, end)` (clipped to the window), or
    /// `None` if the range is empty or holds only NaN. Takes O(log n) block
    /// look-ups: the range is cut into aligned blocks, largest first.
    #[must_use]
    pub fn min_max(&self, start: u64, end: u64) -> Option<(f32, f32)> {
        let first = self.end.saturating_sub(self.values.len() as u64);
        let mut i = start.max(first);
        let end = end.min(self.end);
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        let top = self.levels.len() as u32;
        while i < end {
            let mut k = i.trailing_zeros().min(top);
            while k > 0 && i + (1u64 << k) > end {
                k -= 1;
            }
            if k == 0 {
                let v = self.at(i);
                lo = lo.min(v);
                hi = hi.max(v);
            } else {
                let (offset, mask) = self.levels[k as usize - 1];
                let slot = offset + to_slot(i >> k, mask);
                lo = lo.min(self.mins[slot]);
                hi = hi.max(self.maxs[slot]);
            }
            i += 1u64 << k;
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// The deepest pyramid level (blocks of 2^level samples).
    #[must_use]
    pub fn top_level(&self) -> u32 {
        u32::try_from(self.levels.len()).unwrap_or(u32::MAX)
    }

    /// Minimum and maximum over the whole blocks `[first, end)` of `level`
    /// (block b covers samples `[b·2^level, (b+1)·2^level)`); the blocks
    /// must lie complete inside the window. Reads consecutive memory, so a
    /// frame's columns stream through the cache; level 0 reads the values.
    #[must_use]
    pub fn blocks_min_max(&self, level: u32, first: u64, end: u64) -> Option<(f32, f32)> {
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        if level == 0 {
            for i in first..end {
                let v = self.at(i);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        } else {
            let (offset, mask) = self.levels[level as usize - 1];
            for b in first..end {
                let slot = offset + to_slot(b, mask);
                lo = lo.min(self.mins[slot]);
                hi = hi.max(self.maxs[slot]);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Forgets every sample (the capacity stays).
    pub fn clear(&mut self) {
        self.end = 0;
    }
}

fn to_slot(index: u64, mask: u64) -> usize {
    usize::try_from(index & mask).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(values: &[f32], start: usize, end: usize) -> Option<(f32, f32)> {
        let slice = &values[start..end];
        let lo = slice.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = slice.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        (lo <= hi).then_some((lo, hi))
    }

    #[test]
    fn min_max_matches_brute_force_after_wrapping() {
        let mut ring = MinMaxRing::new(64);
        let mut all = Vec::new();
        for i in 0..300u32 {
            // A pseudo-random but deterministic sequence.
            let v = ((i * 7919) % 113) as f32 - 50.0;
            ring.push(v);
            all.push(v);
            let end = all.len();
            let first = end.saturating_sub(64);
            for start in (first..end).step_by(3) {
                for stop in (start..=end).step_by(5) {
                    assert_eq!(
                        ring.min_max(start as u64, stop as u64),
                        brute(&all, start, stop),
                        "i={i} [{start},{stop})"
                    );
                }
            }
        }
    }

    #[test]
    fn whole_blocks_match_brute_force() {
        let mut ring = MinMaxRing::new(64);
        let mut all = Vec::new();
        for i in 0..200u32 {
            let v = ((i * 37) % 101) as f32;
            ring.push(v);
            all.push(v);
        }
        // Window: samples 136..200. Level 3 blocks 17..25 cover 136..200.
        let lo = all[136..200].iter().copied().fold(f32::INFINITY, f32::min);
        let hi = all[136..200]
            .iter()
            .copied()
            .fold(f32::NEG_INFINITY, f32::max);
        assert_eq!(ring.blocks_min_max(3, 17, 25), Some((lo, hi)));
        assert_eq!(ring.blocks_min_max(0, 136, 200), Some((lo, hi)));
        assert_eq!(ring.top_level(), 5);
    }

    #[test]
    fn ranges_outside_the_window_are_clipped() {
        let mut ring = MinMaxRing::new(8);
        for v in 0..20 {
            ring.push(v as f32);
        }
        assert_eq!(ring.min_max(0, 100), Some((12.0, 19.0)));
        assert_eq!(ring.min_max(30, 40), None);
    }

    #[test]
    fn nan_is_skipped() {
        let mut ring = MinMaxRing::new(8);
        for v in [f32::NAN, 1.0, f32::NAN, -2.0] {
            ring.push(v);
        }
        assert_eq!(ring.min_max(0, 4), Some((-2.0, 1.0)));
        assert_eq!(ring.min_max(0, 1), None);
    }

    #[test]
    fn time_ring_lower_bound() {
        let mut t = TimeRing::new(4);
        assert_eq!(t.lower_bound(1.0), 0);
        for i in 0..6 {
            t.push(f64::from(i));
        }
        // Holds 2, 3, 4, 5 at indices 2..6.
        assert_eq!(t.span(), Span { first: 2, end: 6 });
        assert_eq!(t.lower_bound(0.0), 2);
        assert_eq!(t.lower_bound(3.5), 4);
        assert_eq!(t.lower_bound(9.0), 6);
        assert_eq!(t.upper_bound(3.0), 4);
        assert_eq!(t.upper_bound(1.0), 2);
        for from in 2..=6 {
            for probe in [0.0, 2.0, 3.5, 4.0, 5.0, 9.0] {
                let expected = t.lower_bound(probe).max(from);
                assert_eq!(t.lower_bound_from(from, probe), expected, "{from} {probe}");
            }
        }
        assert_eq!(t.last(), Some(5.0));
        assert_eq!(capacity_for(30_000), 32_768);
    }
}
