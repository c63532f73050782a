//! The plots' axes: 1-2-5 ticks on both axes, y ranges that never zoom into
//! numerical noise, and short tick labels under one fixed y-axis width, so
//! the left edges of every plot line up and the linked time axes match.

use egui::{FontId, Rangef};
use egui_plot::{AxisHints, GridInput, GridMark};

/// Width of every plot's y axis (points). The labels are kept short enough
/// ([`tick_label`]) to fit, so no plot's axis grows past it.
pub const Y_AXIS_WIDTH: f32 = 46.0;

/// Size of the tick labels (points).
const TICK_FONT: f32 = 11.0;

/// The closest two y labels may be (points): a label's height and a bit.
const MIN_LABEL_GAP: f64 = 16.0;

/// Fraction of the data span added above and below an auto-fit range.
const MARGIN: f64 = 0.08;

/// The largest 1, 2 or 5 × 10^k step that puts at least `min_labels` ticks
/// in `[lo, hi]`, and about `target` of them when there is room.
#[must_use]
pub fn nice_step(lo: f64, hi: f64, target: usize, min_labels: usize) -> f64 {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let target = target.max(min_labels).max(1) as f64;
    let rough = span / target;
    let decade = 10f64.powf(rough.log10().floor());
    let mut step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|step| *step >= rough)
        .unwrap_or(10.0 * decade);
    // Too coarse for the minimum: step down 5 → 2 → 1 → 0.5 …
    while tick_count(lo, hi, step) < min_labels {
        step = smaller(step);
    }
    step
}

/// The next 1-2-5 step below `step`.
fn smaller(step: f64) -> f64 {
    let decade = 10f64.powf(step.log10().floor());
    let m = (step / decade).round();
    if m >= 5.0 {
        2.0 * decade
    } else if m >= 2.0 {
        decade
    } else {
        0.5 * decade
    }
}

/// The next step above `step` in 1, 2, 2.5, 5 × 10^k: for a plot too short
/// for its 1-2-5 step, 2.5 keeps three labels where 5 would leave one.
fn larger(step: f64) -> f64 {
    let decade = 10f64.powf(step.log10().floor());
    let m = step / decade;
    let next = [2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .find(|n| *n > m + 1e-9)
        .unwrap_or(10.0);
    next * decade
}

/// Multiples of `step` in `[lo, hi]`.
fn tick_count(lo: f64, hi: f64, step: f64) -> usize {
    let first = (lo / step).ceil();
    let last = (hi / step).floor();
    if last < first {
        0
    } else {
        (last - first) as usize + 1
    }
}

/// The tick values of `step` in `[lo, hi]`.
#[must_use]
pub fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last.min(first + 200))
        .map(|k| k as f64 * step)
        .collect()
}

/// The y range an auto-fit plot shows for data in `[lo, hi]` (none when it
/// holds no samples) and reference lines at `refs`: all of them with a
/// margin, and at least `min_span` tall, centred on the data.
#[must_use]
pub fn y_range(data: Option<(f64, f64)>, refs: &[f64], min_span: f64) -> (f64, f64) {
    let mut lo_hi = data.filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo <= hi);
    for &r in refs.iter().filter(|r| r.is_finite()) {
        lo_hi = Some(lo_hi.map_or((r, r), |(lo, hi)| (lo.min(r), hi.max(r))));
    }
    let Some((lo, hi)) = lo_hi else {
        return (-0.5 * min_span, 0.5 * min_span);
    };
    let margin = (hi - lo) * MARGIN;
    let (lo, hi) = (lo - margin, hi + margin);
    if hi - lo >= min_span {
        return (lo, hi);
    }
    let mid = 0.5 * (lo + hi);
    (mid - 0.5 * min_span, mid + 0.5 * min_span)
}

/// A tick label of at most six characters: as many decimals as the step
/// needs, thousands as `k`, a plain `0` (never `-0`).
#[must_use]
pub fn tick_label(value: f64, step: f64) -> String {
    let (value, step, suffix) = if step >= 1000.0 {
        (value / 1000.0, step / 1000.0, "k")
    } else {
        (value, step, "")
    };
    if value.abs() < step * 1e-6 {
        return "0".to_owned();
    }
    if step < 1e-3 {
        return format!("{value:.0e}");
    }
    // The digits the step needs: 0.5 → 1, 0.25 → 2, 20 → 0.
    let decimals = (0..6)
        .find(|d| {
            let scaled = step * 10f64.powi(*d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .unwrap_or(6) as usize;
    format!("{value:.decimals$}{suffix}").replace('-', "−")
}

/// Grid marks for a y axis: 1-2-5 steps, about one label per 32 points of
/// height and never fewer than three in view.
#[allow(clippy::needless_pass_by_value)] // the signature egui_plot wants
pub fn y_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    // `base_step_size` is the value of 8 points (egui_plot's grid spacing).
    let height_pt = (hi - lo) / input.base_step_size * 8.0;
    let target = (height_pt / 32.0).floor().clamp(3.0, 8.0) as usize;
    let mut step = nice_step(lo, hi, target, 3);
    // A very short plot cannot fit three labels: fewer, but readable ones
    // (egui_plot skips labels closer than their height).
    while height_pt > 0.0 && step / (hi - lo) * height_pt < MIN_LABEL_GAP {
        step = larger(step);
    }
    ticks(lo, hi, step)
        .into_iter()
        .map(|value| GridMark {
            value,
            step_size: step,
        })
        .collect()
}

/// Time-axis marks at 1, 2 or 5 × 10^k seconds, about one label per 55
/// points of width (at least two), with minor marks at a fifth of that
/// (egui_plot's default spacer steps by powers of ten, which leaves a 10 s
/// window with one label).
#[allow(clippy::needless_pass_by_value)] // the signature egui_plot wants
pub fn time_marks(input: GridInput) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return Vec::new();
    }
    let width_pt = span / input.base_step_size * 8.0;
    let target = (width_pt / 55.0).floor().clamp(2.0, 10.0) as usize;
    let major = nice_step(lo, hi, target, 2);
    let minor = major / 5.0;
    let mut marks = Vec::new();
    let (first, last) = ((lo / minor).ceil() as i64, (hi / minor).floor() as i64);
    for k in first..=last.min(first + 1000) {
        let value = k as f64 * minor;
        let step_size = if k % 5 == 0 { major } else { minor };
        marks.push(GridMark { value, step_size });
    }
    marks
}

/// The time axis every plot shows: small labels, allowed closer together
/// than egui_plot's default (60 points), which hid them on narrow plots.
#[must_use]
pub fn x_axis() -> AxisHints<'static> {
    AxisHints::new_x()
        .label_spacing(Rangef::new(30.0, 40.0))
        .tick_label_font(FontId::proportional(TICK_FONT))
}

/// The y axis every plot uses: fixed width, small labels, labels close
/// enough that a short plot still shows three.
#[must_use]
pub fn y_axis() -> AxisHints<'static> {
    AxisHints::new_y()
        .min_thickness(Y_AXIS_WIDTH)
        .label_spacing(Rangef::new(14.0, 16.0))
        .tick_label_font(FontId::proportional(TICK_FONT))
        .formatter(|mark, _range| tick_label(mark.value, mark.step_size))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(lo: f64, hi: f64) -> Vec<String> {
        let step = nice_step(lo, hi, 3, 3);
        ticks(lo, hi, step)
            .into_iter()
            .map(|v| tick_label(v, step))
            .collect()
    }

    #[test]
    fn at_least_three_labels_for_the_spans_that_showed_one() {
        // Forces from −50 to +28 N showed only "0".
        let (lo, hi) = y_range(Some((-50.0, 28.0)), &[], 5.0);
        let l = labels(lo, hi);
        assert!(l.len() >= 3, "{l:?}");
        assert!(
            l.contains(&"0".to_owned()) && l.contains(&"−40".to_owned()),
            "{l:?}"
        );
        // ζ between 0.5 and 1.0 showed only "1".
        let (lo, hi) = y_range(Some((0.5, 1.0)), &[], 0.5);
        let l = labels(lo, hi);
        assert!(l.len() >= 3, "{l:?}");
        assert!(l.iter().all(|s| s.len() <= 6), "{l:?}");
        // W at rest: noise of 1e-9 J around 4e-10.
        let (lo, hi) = y_range(Some((4e-10, 1.4e-9)), &[], 0.5);
        assert!(
            (hi - lo - 0.5).abs() < 1e-12,
            "the minimum span: {lo}..{hi}"
        );
        let l = labels(lo, hi);
        assert!(l.len() >= 3, "{l:?}");
        assert!(l.iter().all(|s| !s.contains('e')), "no noise digits: {l:?}");
    }

    #[test]
    fn steps_are_one_two_five_and_ticks_fit_the_axis_width() {
        for (lo, hi) in [
            (0.0, 1.0),
            (-3.3, 7.1),
            (0.0, 0.0007),
            (-2e4, 9e4),
            (1e6, 1.0003e6),
        ] {
            let step = nice_step(lo, hi, 5, 3);
            let m = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|x| (m - x).abs() < 1e-9),
                "{lo}..{hi}: step {step}"
            );
            let t = ticks(lo, hi, step);
            assert!(t.len() >= 3 && t.len() <= 12, "{lo}..{hi}: {t:?}");
            for v in t {
                let s = tick_label(v, step);
                assert!(s.chars().count() <= 8, "{s}");
            }
        }
    }

    #[test]
    fn y_marks_keep_labels_apart_on_short_plots_and_give_three_on_tall_ones() {
        let marks = |lo: f64, hi: f64, height_pt: f64| {
            let input = GridInput {
                bounds: (lo, hi),
                base_step_size: (hi - lo) / height_pt * 8.0,
            };
            y_marks(input)
        };
        // ζ over 70 points: 0.2 apart would be 13.5 points.
        let short = marks(0.03, 1.07, 70.0);
        let gap = short[0].step_size / 1.04 * 70.0;
        assert!(gap >= MIN_LABEL_GAP, "{short:?}");
        assert!(short.len() >= 2, "{short:?}");
        // The same over 126 points (the default layout): three or more.
        assert!(marks(0.03, 1.07, 126.0).len() >= 3);
        assert!(marks(-57.0, 34.0, 126.0).len() >= 3);
        assert!((larger(0.2) - 0.25).abs() < 1e-12);
        assert!((larger(0.25) - 0.5).abs() < 1e-12);
        assert!((larger(5.0) - 10.0).abs() < 1e-12);
        assert!(short.len() >= 3, "0.25 apart: {short:?}");
        assert_eq!(tick_label(0.75, 0.25), "0.75");
    }

    #[test]
    fn reference_lines_and_empty_plots_have_a_range() {
        assert_eq!(y_range(None, &[], 2.0), (-1.0, 1.0));
        let (lo, hi) = y_range(Some((1.0, 2.0)), &[-10.0], 0.5);
        assert!(lo < -10.0 && hi > 2.0);
        assert_eq!(tick_label(-0.0, 0.5), "0");
        assert_eq!(tick_label(-0.5, 0.5), "−0.5");
        assert_eq!(tick_label(20_000.0, 10_000.0), "20k");
    }
}
