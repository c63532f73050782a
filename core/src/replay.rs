//! Offline replay (DESIGN §6): the controller alone, fed by logged sensor
//! samples held between rows, ticking on the 2 ms grid.

use std::io::Read;

use crate::admittance::{Controller, ControllerInput};
use crate::log_csv::{LogReadError, LogRow, read_columns};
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

/// Runs the controller over `samples` at ticks t_k = t_0 + k·dt up to the
/// last sample's time, each tick holding the last sample with time ≤
/// t_k + 1e‑9, and hands each log row to `sink`. `detached` is latched once
/// a held sample has min f_i < f_min (the detachment criterion of DESIGN §7).
///
/// # Errors
/// Invalid parameters or a dt that is not finite and > 0 (named `dt`).
pub fn replay(
    samples: &[SensorSample],
    params: Params,
    dt_s: f64,
    mut sink: impl FnMut(&LogRow),
) -> Result<usize, ParamError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(ParamError {
            field: "dt",
            rule: "must be finite and > 0",
        });
    }
    let mut controller = Controller::new(params)?;
    let Some(first) = samples.first() else {
        return Ok(0);
    };
    let (t0, t_end) = (first.time_s, samples[samples.len() - 1].time_s);
    let mut held = 0;
    let mut detached = false;
    let mut k: u32 = 0;
    loop {
        let t = t0 + f64::from(k) * dt_s;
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
    Ok(k as usize)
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
        let n = replay(&samples, Params::default(), 0.002, |r| rows.push(*r)).expect("run");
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
    fn slack_takes_a_row_a_hair_after_the_tick() {
        let text = "time(sec),f_x(N),f_y(N),tau_z(Nm),f_1(N),f_2(N),f_3(N),f_4(N)\n\
                    0,0,0,0,0,0,0,0\n0.0040000000005,7,0,0,0,0,0,0\n";
        let samples = read_samples(text.as_bytes()).expect("read");
        let mut rows = Vec::new();
        replay(&samples, Params::default(), 0.002, |r| rows.push(*r)).expect("run");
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
        let e = replay(&samples, Params::default(), 0.0, |_| {}).unwrap_err();
        assert_eq!(e.field, "dt");
    }
}
