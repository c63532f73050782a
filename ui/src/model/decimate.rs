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

/// Decimated points of every signal of a [`History`] for one [`View`].
#[derive(Debug, Default, Clone)]
pub struct Decimator {
    edges: Vec<u64>,
    points: Vec<Vec<PlotPoint>>,
    view: Option<View>,
    raw: bool,
}

impl Decimator {
    /// Recomputes every series for `view`.
    ///
    /// When the window holds no more than two samples per column the
    /// samples themselves are kept (nothing to reduce); otherwise each
    /// non-empty column gives two points at its centre, its minimum and
    /// its maximum, so spikes of a single tick stay visible at any zoom.
    /// One sample on each side of the window is included so lines reach
    /// the edges.
    pub fn prepare(&mut self, history: &History, view: View) {
        let n = history.signal_count();
        self.points.resize_with(n, Vec::new);
        for p in &mut self.points {
            p.clear();
        }
        self.view = Some(view);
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
                let ring = history.series(s);
                out.extend((first..end).map(|i| PlotPoint::new(times.at(i), ring.at(i))));
            }
            return;
        }
        self.edges.clear();
        self.edges.push(first);
        #[allow(clippy::cast_precision_loss)]
        let width_s = (view.end_s - view.start_s) / columns as f64;
        for c in 1..columns {
            #[allow(clippy::cast_precision_loss)]
            let t = view.start_s + width_s * c as f64;
            self.edges.push(times.lower_bound(t).clamp(first, end));
        }
        self.edges.push(end);
        for pair in self.edges.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if a >= b {
                continue;
            }
            let x = 0.5 * (times.at(a) + times.at(b - 1));
            for (s, out) in self.points.iter_mut().enumerate() {
                if let Some((lo, hi)) = history.series(s).min_max(a, b) {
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
        let mut d = Decimator::default();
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
        let mut d = Decimator::default();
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
    fn a_window_outside_the_data_is_empty() {
        let h = ramp(1000);
        let mut d = Decimator::default();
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

    fn h_view() -> View {
        View {
            start_s: 0.0,
            end_s: 1.0,
            columns: 10,
        }
    }
}
