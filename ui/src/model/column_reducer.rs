//! Reduces each series to what one pixel column can show: its minimum and
//! maximum. The work per frame depends on the plot's width, not on how much
//! history is held: column edges come from binary searches on the shared
//! time ring, and each column's extremes from the rings' min/max pyramids.
//! The output buffers are kept between frames, so a frame allocates
//! nothing once they have grown.

use egui_plot::PlotPoint;

use super::history::History;

/// The time window and pixel width a plot shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Left edge (s).
    pub start_s: f64,
    /// Right edge (s).
    pub end_s: f64,
    /// Pixel columns across the plot.
    pub columns: usize,
}

/// Each signal of a [`History`] reduced to its per-pixel-column min/max
/// points for one [`View`] (what the plots draw; not the server's
/// telemetry decimation, `tandem_core::telemetry::Decimator`).
#[derive(Debug, Default, Clone)]
pub struct ColumnReducer {
    edges: Vec<u64>,
    points: Vec<Vec<PlotPoint>>,
    view: Option<View>,
    raw: bool,
}

impl ColumnReducer {
    /// Recomputes every series for `view`.
    ///
    /// When the window holds no more than two samples per column the
    /// samples themselves are kept (nothing to reduce); otherwise each
    /// non-empty column gives two points at its centre, its minimum and
    /// its maximum, so spikes of a single tick stay visible at any zoom.
    /// One sample on each side of the window is included so lines reach
    /// the edges.
    pub fn prepare(&mut self, history: &History, view: View) {
        self.prepare_some(history, view, |_| true);
    }

    /// [`Self::prepare`] for the signals `wanted` says (by index) only; the
    /// others are left empty. The plots reduce what they draw, so hidden
    /// series and plots not shown cost nothing.
    pub fn prepare_some(&mut self, history: &History, view: View, wanted: impl Fn(usize) -> bool) {
        let n = history.signal_count();
        self.points.resize_with(n, Vec::new);
        self.view = Some(view);
        if n == 0 {
            return;
        }
        for p in &mut self.points {
            p.clear();
        }
        let times = history.times();
        let span = times.span();
        let columns = view.columns.max(1);
        if span.is_empty() || view.end_s <= view.start_s {
            return;
        }
        let first = times
            .lower_bound(view.start_s)
            .saturating_sub(1)
            .max(span.first);
        let end = (times.upper_bound(view.end_s) + 1).min(span.end);
        if first >= end {
            return;
        }
        self.raw = end - first <= 2 * columns as u64;
        if self.raw {
            for (s, out) in self.points.iter_mut().enumerate() {
                if !wanted(s) {
                    continue;
                }
                let ring = history.series(s);
                out.extend((first..end).map(|i| PlotPoint::new(times.at(i), ring.at(i))));
            }
            return;
        }
        // Column edges are snapped to whole blocks of one pyramid level
        // (about a quarter of a column wide), so each column reads a few
        // consecutive blocks per signal: O(columns) and cache-friendly,
        // however long the history. Every sample still lands in exactly one
        // column, so a one-tick spike is never lost; an edge moves by at
        // most a quarter column, which no one can see.
        let per_column = (end - first) / columns as u64;
        let top = history.series(0).top_level();
        let level = (per_column / 4).max(1).ilog2().min(top);
        let block = 1u64 << level;
        self.edges.clear();
        self.edges.push(first);
        let width_s = (view.end_s - view.start_s) / columns as f64;
        let mut at = first;
        for c in 1..columns {
            let t = view.start_s + width_s * c as f64;
            at = times.lower_bound_from(at, t).min(end);
            let snapped = (at / block * block).clamp(first, end);
            self.edges
                .push(snapped.max(*self.edges.last().unwrap_or(&first)));
        }
        self.edges.push(end);
        for pair in self.edges.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if a >= b {
                continue;
            }
            let x = 0.5 * (times.at(a) + times.at(b - 1));
            // Whole blocks inside [a, b), and the ragged ends (only the
            // first and last columns have them).
            let inner_a = a.div_ceil(block);
            let inner_b = b / block;
            for (s, out) in self.points.iter_mut().enumerate() {
                if !wanted(s) {
                    continue;
                }
                let ring = history.series(s);
                let extremes = if inner_a < inner_b {
                    let mid = ring.blocks_min_max(level, inner_a, inner_b);
                    let head = ring.min_max(a, inner_a * block);
                    let tail = ring.min_max(inner_b * block, b);
                    merge(merge(mid, head), tail)
                } else {
                    ring.min_max(a, b)
                };
                if let Some((lo, hi)) = extremes {
                    out.push(PlotPoint::new(x, lo));
                    if hi > lo {
                        out.push(PlotPoint::new(x, hi));
                    }
                }
            }
        }
    }

    /// The points of signal `index` from the last [`Self::prepare`].
    #[must_use]
    pub fn points(&self, index: usize) -> &[PlotPoint] {
        self.points.get(index).map_or(&[], Vec::as_slice)
    }

    /// The view of the last [`Self::prepare`].
    #[must_use]
    pub fn view(&self) -> Option<View> {
        self.view
    }

    /// Whether the last view was drawn from raw samples (few enough).
    #[must_use]
    pub fn is_raw(&self) -> bool {
        self.raw
    }

    /// Total points across all series (what the plots will draw).
    #[must_use]
    pub fn point_count(&self) -> usize {
        self.points.iter().map(Vec::len).sum()
    }
}

fn merge(a: Option<(f32, f32)>, b: Option<(f32, f32)>) -> Option<(f32, f32)> {
    match (a, b) {
        (Some((l1, h1)), Some((l2, h2))) => Some((l1.min(l2), h1.max(h2))),
        (x, None) | (None, x) => x,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: u32) -> History {
        let mut h = History::new(2, n as usize);
        for i in 0..n {
            let t = f64::from(i) * 0.002;
            // Signal 0: a ramp with one spike; signal 1: constant.
            let spike = if i == n / 2 { 1000.0 } else { 0.0 };
            h.push_row(t, [(i % 100) as f32 + spike, 7.0]);
        }
        h
    }

    #[test]
    fn few_samples_are_kept_as_they_are() {
        let h = ramp(50);
        let mut d = ColumnReducer::default();
        d.prepare(
            &h,
            View {
                start_s: 0.0,
                end_s: 1.0,
                columns: 400,
            },
        );
        assert!(d.is_raw());
        assert_eq!(d.points(0).len(), 50);
        assert!(
            (d.points(0)[3].y - 3.0).abs() < 1e-9,
            "{:?}",
            d.points(0)[3]
        );
    }

    #[test]
    fn many_samples_reduce_to_two_per_column_and_keep_the_spike() {
        let h = ramp(100_000);
        let mut d = ColumnReducer::default();
        let view = View {
            start_s: 0.0,
            end_s: 200.0,
            columns: 500,
        };
        d.prepare(&h, view);
        assert!(!d.is_raw());
        assert!(d.points(0).len() <= 2 * 500 + 2, "{}", d.points(0).len());
        let peak = d.points(0).iter().map(|p| p.y).fold(f64::MIN, f64::max);
        assert!((peak - 1000.0).abs() < 1e-9, "peak {peak}");
        assert!(d.points(1).iter().all(|p| (p.y - 7.0).abs() < 1e-9));
        let xs: Vec<f64> = d.points(0).iter().map(|p| p.x).collect();
        assert!(xs.windows(2).all(|w| w[0] <= w[1]), "x stays sorted");
    }

    #[test]
    fn the_extremes_of_a_wrapped_zoomed_out_window_are_exact() {
        let mut h = History::new(1, 4096);
        let mut all = Vec::new();
        for i in 0..10_000u32 {
            let v = ((i * 7919) % 1009) as f32 - 500.0;
            h.push_row(f64::from(i) * 0.002, [v]);
            all.push(v);
        }
        let mut d = ColumnReducer::default();
        // From mid-window to the end: ragged first block, wrapped ring.
        let start_s = 7000.0 * 0.002 + 0.0007;
        d.prepare(
            &h,
            View {
                start_s,
                end_s: 20.0,
                columns: 97,
            },
        );
        let ys: Vec<f64> = d.points(0).iter().map(|p| p.y).collect();
        let lo = ys.iter().copied().fold(f64::MAX, f64::min);
        let hi = ys.iter().copied().fold(f64::MIN, f64::max);
        // The window starts inside sample 7000's tick: 7000.. are drawn.
        let want = &all[7000..];
        let want_lo = want.iter().copied().fold(f32::MAX, f32::min);
        let want_hi = want.iter().copied().fold(f32::MIN, f32::max);
        assert!((lo - f64::from(want_lo)).abs() < 1e-9 && (hi - f64::from(want_hi)).abs() < 1e-9);
        assert!(d.points(0).len() <= 2 * 97);
    }

    #[test]
    fn a_window_outside_the_data_is_empty() {
        let h = ramp(1000);
        let mut d = ColumnReducer::default();
        d.prepare(
            &h,
            View {
                start_s: 100.0,
                end_s: 101.0,
                columns: 100,
            },
        );
        assert!(d.points(0).len() <= 1);
        d.prepare(&History::new(2, 8), h_view());
        assert_eq!(d.point_count(), 0);
    }

    #[test]
    fn only_the_wanted_signals_are_reduced() {
        let h = ramp(20_000);
        let mut d = ColumnReducer::default();
        let view = View {
            start_s: 0.0,
            end_s: 40.0,
            columns: 100,
        };
        d.prepare(&h, view);
        assert!(!d.points(0).is_empty() && !d.points(1).is_empty());
        d.prepare_some(&h, view, |s| s == 1);
        assert!(d.points(0).is_empty(), "an unwanted series is emptied");
        assert!(d.points(1).iter().all(|p| (p.y - 7.0).abs() < 1e-9));
        assert!(!d.points(1).is_empty());
    }

    fn h_view() -> View {
        View {
            start_s: 0.0,
            end_s: 1.0,
            columns: 10,
        }
    }
}
