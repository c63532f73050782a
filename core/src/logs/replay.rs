//! Offline replay (DESIGN §6): the controller alone, fed by logged sensor
//! samples held between rows, ticking on the 2 ms grid.
//!
//! A replay is bounded before it starts: `dt` must lie
//! in [`MIN_DT_S`] … [`MAX_DT_S`], and the ticks the input's time span needs
//! at that `dt` must not exceed a limit (by default [`MAX_REPLAY_TICKS`],
//! 24 h of 2 ms ticks). [`plan`] says so from the samples alone, so a caller
//! checks before it creates any output; ticks count in `u64`.

use std::io::Read;

use thiserror::Error;

use crate::admittance::{Controller, ControllerInput};
use crate::logs::format::{LogReadError, LogRow, ns_to_s, read_columns, whole_ns};
use crate::params::{ParamError, Params};

/// The columns a replay input must have (any others are ignored).
pub const INPUT_COLUMNS: [&str; 8] = [
    "time(sec)",
    "f_x(N)",
    "f_y(N)",
    "tau_z(Nm)",
    "f_1(N)",
    "f_2(N)",
    "f_3(N)",
    "f_4(N)",
];

/// Slack (s) when matching a tick's time to the last row at or before it.
pub const TIME_SLACK_S: f64 = 1e-9;

/// The nominal control period (s).
pub const CONTROL_PERIOD_S: f64 = 0.002;

/// The nominal control period (ns): grid times are k · this, divided once
/// ([`crate::logs::format::grid_time_s`]).
pub const CONTROL_PERIOD_NS: u64 = 2_000_000;

/// Default limit on a replay's ticks: 24 h of 2 ms ticks (43.2 M rows, about
/// 10 GB of log CSV). `tandem replay --max-ticks` sets another.
pub const MAX_REPLAY_TICKS: u64 = 43_200_000;

/// Smallest replay period (s): 10 µs, 200 times finer than the loop's.
pub const MIN_DT_S: f64 = 1e-5;

/// Largest replay period (s).
pub const MAX_DT_S: f64 = 1.0;

/// Why a replay does not run (nothing was handed to the sink).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ReplayError {
    /// A controller parameter breaks its rule.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// `dt` is not finite or outside [`MIN_DT_S`] … [`MAX_DT_S`].
    #[error("`dt` = {dt_s} s: must be finite and within {MIN_DT_S} … {MAX_DT_S} s")]
    Dt {
        /// The period asked for (s).
        dt_s: f64,
    },
    /// The input's time span needs more ticks than the limit allows.
    #[error(
        "the input's `time(sec)` spans {first_s} … {last_s} s: at dt = {dt_s} s that is \
         {ticks:e} ticks, more than the limit `max_ticks` = {max_ticks} \
         (default {MAX_REPLAY_TICKS}: 24 h of 2 ms ticks)"
    )]
    TooManyTicks {
        /// The first sample's time (s).
        first_s: f64,
        /// The last sample's time (s).
        last_s: f64,
        /// The period (s).
        dt_s: f64,
        /// Ticks the span needs (may be huge or infinite).
        ticks: f64,
        /// The limit.
        max_ticks: u64,
    },
}

/// The number of ticks a replay of `samples` at `dt_s` runs (t_k = t_0 +
/// k·dt up to the last sample's time), checked against `max_ticks`.
///
/// # Errors
/// [`ReplayError::Dt`] or [`ReplayError::TooManyTicks`].
pub fn plan(samples: &[SensorSample], dt_s: f64, max_ticks: u64) -> Result<u64, ReplayError> {
    if !(dt_s.is_finite() && (MIN_DT_S..=MAX_DT_S).contains(&dt_s)) {
        return Err(ReplayError::Dt { dt_s });
    }
    let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
        return Ok(0);
    };
    // Times are finite (read_samples), but their difference may not be.
    let ticks = ((last.time_s - first.time_s + TIME_SLACK_S) / dt_s).floor() + 1.0;
    // a limit near 2^53 is as good as exact
    let limit = max_ticks as f64;
    if !(ticks.is_finite() && ticks <= limit) {
        return Err(ReplayError::TooManyTicks {
            first_s: first.time_s,
            last_s: last.time_s,
            dt_s,
            ticks,
            max_ticks,
        });
    }
    // 1 ≤ ticks ≤ limit
    Ok(ticks.max(0.0) as u64)
}

/// One logged sensor sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSample {
    /// Its time (s).
    pub time_s: f64,
    /// u_h = [f_x, f_y, τ_z].
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4.
    pub f: [f64; 4],
}

/// Reads a replay input: the columns of [`INPUT_COLUMNS`], time strictly
/// increasing.
///
/// # Errors
/// A missing column, a non-numeric cell (row and column named), a time that
/// does not increase, or no rows.
pub fn read_samples<R: Read>(input: R) -> Result<Vec<SensorSample>, LogReadError> {
    let table = read_columns(input, &INPUT_COLUMNS)?;
    let mut out: Vec<SensorSample> = Vec::with_capacity(table.rows.len());
    for (k, r) in table.rows.iter().enumerate() {
        let s = SensorSample {
            time_s: r[0],
            u_h: [r[1], r[2], r[3]],
            f: [r[4], r[5], r[6], r[7]],
        };
        if let Some(prev) = out.last()
            && s.time_s <= prev.time_s
        {
            return Err(LogReadError::NonIncreasingTime {
                row: k + 1,
                time: s.time_s,
                previous: prev.time_s,
            });
        }
        out.push(s);
    }
    if out.is_empty() {
        return Err(LogReadError::Empty);
    }
    Ok(out)
}

/// The time of tick `k` of a replay from `t0_s` at `dt_s`: t_0 + k·dt, with
/// k·dt an exact count of nanoseconds divided once when `dt_s` is a whole
/// number of nanoseconds (and the whole sum so when `t0_s` is too), so the
/// log's `time(sec)` prints as the grid time it is (`4.116`, not
/// `4.115999999999769`). Other periods keep t_0 + k as f64 · dt.
#[must_use]
pub fn tick_time_s(t0_s: f64, dt_s: f64, k: u64) -> f64 {
    match (whole_ns(dt_s), whole_ns(t0_s)) {
        (Some(dt), Some(t0)) => ns_to_s(i128::from(t0) + i128::from(k) * i128::from(dt)),
        (Some(dt), None) => t0_s + ns_to_s(i128::from(k) * i128::from(dt)),
        // k ≤ max_ticks, far below 2^53 by default
        _ => t0_s + k as f64 * dt_s,
    }
}

/// Runs the controller over `samples` at ticks t_k = t_0 + k·dt
/// ([`tick_time_s`]) up to the last sample's time, each tick holding the
/// last sample with time ≤
/// t_k + 1e‑9, and hands each log row to `sink`. `detached` is latched once
/// a held sample has min f_i < f_min (the detachment criterion of DESIGN §7).
/// At most `max_ticks` ticks run; an input that needs more is refused whole.
///
/// # Errors
/// Invalid parameters, `dt` or span ([`ReplayError`]), before any row.
pub fn replay(
    samples: &[SensorSample],
    params: Params,
    dt_s: f64,
    max_ticks: u64,
    mut sink: impl FnMut(&LogRow),
) -> Result<u64, ReplayError> {
    plan(samples, dt_s, max_ticks)?;
    let mut controller = Controller::new(params)?;
    let Some(first) = samples.first() else {
        return Ok(0);
    };
    let (t0, t_end) = (first.time_s, samples[samples.len() - 1].time_s);
    let mut held = 0;
    let mut detached = false;
    let mut k: u64 = 0;
    // `plan` bounds the count; the loop's own bound keeps it so whatever
    // the rounding of t_k.
    while k < max_ticks {
        let t = tick_time_s(t0, dt_s, k);
        if t > t_end + TIME_SLACK_S {
            break;
        }
        while held + 1 < samples.len() && samples[held + 1].time_s <= t + TIME_SLACK_S {
            held += 1;
        }
        let s = &samples[held];
        detached |= s.f.iter().copied().fold(f64::INFINITY, f64::min) < params.f_min;
        let tick = controller.step(&ControllerInput {
            u_h: s.u_h,
            f: s.f,
            dt_s,
        });
        sink(&LogRow {
            time_s: t,
            tick,
            detached,
        });
        k += 1;
    }
    Ok(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    const INPUT: &str = "time(sec), f_x(N), f_y(N), tau_z(Nm), f_1(N), f_2(N), f_3(N), f_4(N), extra\n\
        0.0, 10, 0, 0, -5, -5, -5, -5, 1\n\
        0.005, 10, 0, 1, -50, -5, -5, -5, 1\n\
        0.01, 0, 0, 0, 0, 0, 0, 0, 1\n";

    #[test]
    fn ticks_hold_the_last_row_on_the_grid() {
        let samples = read_samples(INPUT.as_bytes()).expect("read");
        let mut rows = Vec::new();
        let n = replay(&samples, Params::default(), 0.002, MAX_REPLAY_TICKS, |r| {
            rows.push(*r);
        })
        .expect("run");
        // t = 0, 0.002, …, 0.010: six ticks.
        assert_eq!(n, 6);
        let times: Vec<f64> = rows.iter().map(|r| r.time_s).collect();
        for (k, t) in times.iter().enumerate() {
            assert!((t - 0.002 * f64::from(u32::try_from(k).expect("small"))).abs() < 1e-15);
        }
        // Ticks 0–2 (t ≤ 0.004) hold row 0; 0.006, 0.008 hold row 1; 0.010 row 2.
        let taus: Vec<f64> = rows.iter().map(|r| r.tick.u_h[2]).collect();
        assert_eq!(taus, vec![0.0, 0.0, 0.0, 1.0, 1.0, 0.0]);
        let det: Vec<bool> = rows.iter().map(|r| r.detached).collect();
        assert_eq!(det, vec![false, false, false, true, true, true], "latched");
    }

    #[test]
    fn tick_times_are_exact_grid_times() {
        // 2 ms from 0: k · 2 000 000 ns divided once prints shortest.
        assert_eq!(tick_time_s(0.0, 0.002, 2058).to_string(), "4.116");
        assert_eq!(tick_time_s(0.0, 0.002, 9).to_string(), "0.018");
        assert_eq!((9.0 * 0.002f64).to_string(), "0.018000000000000002");
        // From a whole-ns start, the sum too.
        assert_eq!(tick_time_s(0.5, 0.002, 9).to_string(), "0.518");
        assert_eq!(tick_time_s(-0.1, 0.003, 7).to_string(), "-0.079");
        // A dt that is not whole nanoseconds keeps the old formula.
        let dt = 1.0 / 3.0 * 1e-3;
        assert_eq!(tick_time_s(0.0, dt, 5), 5.0 * dt);
        // A replay's rows carry them.
        let text = "time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n\
                    0,0,0,0,0,0,0,0\n4.2,1,0,0,0,0,0,0\n";
        let samples = read_samples(text.as_bytes()).expect("read");
        let mut times = Vec::new();
        replay(&samples, Params::default(), 0.002, MAX_REPLAY_TICKS, |r| {
            times.push(r.time_s.to_string());
        })
        .expect("run");
        assert_eq!(times.len(), 2101);
        for (k, t) in times.iter().enumerate() {
            let ms = 2 * k;
            let want = match (ms / 1000, ms % 1000) {
                (s, 0) => s.to_string(),
                (s, r) => format!("{s}.{r:03}").trim_end_matches('0').to_owned(),
            };
            assert_eq!(t, &want, "tick {k}");
        }
    }

    #[test]
    fn slack_takes_a_row_a_hair_after_the_tick() {
        let text = "time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n\
                    0,0,0,0,0,0,0,0\n0.0040000000005,7,0,0,0,0,0,0\n";
        let samples = read_samples(text.as_bytes()).expect("read");
        let mut rows = Vec::new();
        replay(&samples, Params::default(), 0.002, MAX_REPLAY_TICKS, |r| {
            rows.push(*r);
        })
        .expect("run");
        assert_eq!(rows.len(), 3);
        assert!((rows[2].tick.u_h[0] - 7.0).abs() < f64::EPSILON);
    }

    #[test]
    fn input_errors() {
        let e = read_samples("time(sec),f_x(N)\n0,1\n".as_bytes()).unwrap_err();
        assert_eq!(e.to_string(), "missing column `f_y(N)`");
        let bad_time = "time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n\
                        0,0,0,0,0,0,0,0\n0,0,0,0,0,0,0,0\n";
        let e = read_samples(bad_time.as_bytes()).unwrap_err();
        assert!(
            matches!(e, LogReadError::NonIncreasingTime { row: 2, .. }),
            "{e}"
        );
        let header_only = "time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n";
        assert!(matches!(
            read_samples(header_only.as_bytes()),
            Err(LogReadError::Empty)
        ));
        let samples = read_samples(INPUT.as_bytes()).expect("read");
        let e = replay(&samples, Params::default(), 0.0, MAX_REPLAY_TICKS, |_| {}).unwrap_err();
        assert_eq!(e, ReplayError::Dt { dt_s: 0.0 });
        assert!(
            e.to_string().starts_with("`dt` = 0 s: must be finite"),
            "{e}"
        );
    }

    fn two_rows(last_s: f64) -> Vec<SensorSample> {
        let row = |time_s| SensorSample {
            time_s,
            u_h: [1.0, 0.0, 0.0],
            f: [-5.0; 4],
        };
        vec![row(0.0), row(last_s)]
    }

    #[test]
    fn a_dt_outside_its_range_is_refused_before_any_row() {
        let samples = two_rows(0.01);
        for dt_s in [
            1e-12,
            0.0,
            -0.002,
            f64::NAN,
            f64::INFINITY,
            MIN_DT_S / 2.0,
            MAX_DT_S * 2.0,
        ] {
            let mut rows = 0;
            let e = replay(&samples, Params::default(), dt_s, MAX_REPLAY_TICKS, |_| {
                rows += 1;
            })
            .expect_err("refused");
            assert!(matches!(e, ReplayError::Dt { .. }), "{dt_s}: {e}");
            assert_eq!(rows, 0, "{dt_s}");
        }
        for dt_s in [MIN_DT_S, MAX_DT_S] {
            assert!(plan(&samples, dt_s, MAX_REPLAY_TICKS).is_ok(), "{dt_s}");
        }
    }

    #[test]
    fn a_span_beyond_the_tick_limit_is_refused_before_any_row() {
        let samples = two_rows(1e300);
        let mut rows = 0;
        let e = replay(&samples, Params::default(), 0.002, MAX_REPLAY_TICKS, |_| {
            rows += 1;
        })
        .expect_err("refused");
        assert_eq!(rows, 0);
        assert!(
            matches!(
                e,
                ReplayError::TooManyTicks {
                    max_ticks: MAX_REPLAY_TICKS,
                    ..
                }
            ),
            "{e}"
        );
        let text = e.to_string();
        assert!(text.contains("`max_ticks` = 43200000"), "{text}");
        // An infinite span (finite times, overflowing difference) too.
        let wide = vec![
            SensorSample {
                time_s: -1e308,
                ..samples[0]
            },
            SensorSample {
                time_s: 1e308,
                ..samples[1]
            },
        ];
        assert!(matches!(
            plan(&wide, 0.002, u64::MAX),
            Err(ReplayError::TooManyTicks { .. })
        ));
    }

    #[test]
    fn the_limit_is_exact_and_counts_past_u32() {
        let samples = read_samples(INPUT.as_bytes()).expect("read");
        // Six ticks (0 … 10 ms at 2 ms): five is one too few.
        assert_eq!(plan(&samples, 0.002, 6), Ok(6));
        assert!(matches!(
            plan(&samples, 0.002, 5),
            Err(ReplayError::TooManyTicks { .. })
        ));
        let n = replay(&samples, Params::default(), 0.002, 6, |_| {}).expect("runs");
        assert_eq!(n, 6);
        // 10^7 s at 1 ms: 10^10 + 1 ticks, beyond u32 (a u32 counter wrapped
        // and never ended).
        assert_eq!(plan(&two_rows(1e7), 1e-3, u64::MAX), Ok(10_000_000_001));
    }

    #[test]
    fn plan_matches_the_rows_replay_writes() {
        for (last_s, dt_s) in [(0.01, 0.002), (1.0, 0.003), (0.5, 1e-4), (2.0, 0.7)] {
            let samples = two_rows(last_s);
            let planned = plan(&samples, dt_s, MAX_REPLAY_TICKS).expect("plan");
            let mut rows = 0u64;
            let n = replay(&samples, Params::default(), dt_s, MAX_REPLAY_TICKS, |_| {
                rows += 1;
            })
            .expect("run");
            assert_eq!((n, rows), (planned, planned), "{last_s} s at {dt_s} s");
        }
    }
}
