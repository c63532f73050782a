//! The predictive BAP's fit of a recorded log, as both
//! `tandem calibrate bap` and `POST /api/calibration/bap` make it: the
//! columns read, the ticks up to a detachment, the fit (at a given τ̂ or
//! the best of the grid), and the rules a fit must meet before it may
//! become a parameter patch. One place, so the CLI and the server refuse
//! the same fits with the same words.

use std::io::Read;

use thiserror::Error;

use crate::barrier::calibration::{BapFit, BapFitError, BapFitter, BapTick};
use crate::logs::format::{LogReadError, stream_columns};
use crate::params::numeric_param;

/// The log columns the fit reads (DESIGN §6), in this order.
pub const FIT_COLUMNS: [&str; 8] = [
    "time(sec)",
    "dt(sec)",
    "omega_z(rad/s)",
    "f_1(N)",
    "f_2(N)",
    "f_3(N)",
    "f_4(N)",
    "detached",
];

/// The least share of Δ²δ's variance a usable fit explains.
pub const MIN_R_SQUARED: f64 = 0.5;

/// The rule of [`MIN_R_SQUARED`], in words.
pub const R_SQUARED_RULE: &str = "must be at least 0.5: record a trial in which the robot turns back and \
     forth while the person holds still (the calibration trial, docs/experiments.md)";

/// A fit that is no model of the cup: the value and the rule it breaks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("`{field}` {rule}")]
pub struct FitRefusal {
    /// `s_hat`, `b_hat` or `r_squared`.
    pub field: &'static str,
    /// The rule it broke (the parameter's own, for ŝ and b̂).
    pub rule: &'static str,
}

/// Why a log gave no usable fit.
#[derive(Debug, Error)]
pub enum LogFitError {
    /// `tau_hat` breaks the parameter's rule.
    #[error("`tau_hat` {0}")]
    TauHat(&'static str),
    /// The log could not be read (a missing column, a bad cell).
    #[error(transparent)]
    Read(#[from] LogReadError),
    /// Too few samples, or no turning to fit.
    #[error(transparent)]
    Fit(#[from] BapFitError),
    /// A fit was made but breaks a rule: it must not become a patch.
    #[error("{refusal} (s_hat = {s_hat:.1} N/rad, b_hat = {b_hat:.2} N·s/rad, R² = {r_squared:.3})", s_hat = .fit.s_hat, b_hat = .fit.b_hat, r_squared = .fit.r_squared)]
    Refused {
        /// The fit.
        fit: BapFit,
        /// The rule it broke.
        refusal: FitRefusal,
    },
}

/// The fit and how much of the log it read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogFit {
    /// ŝ, b̂, τ̂ and R².
    pub fit: BapFit,
    /// Ticks read, up to the first detached one.
    pub ticks: usize,
}

/// More time than a row's own dt (s) between two rows means rows are
/// missing (the loop's grid is 2 ms; a late tick's dt covers its lateness).
const GAP_S: f64 = 0.001;

/// The rows of [`FIT_COLUMNS`] as ticks, up to the first detached one:
/// once the object has left the cup the chambers say nothing of heading.
/// Where `time(sec)` moves on by more than the row's own `dt(sec)`, rows
/// are missing (a recorder that dropped records): the tick carries the
/// whole time since the last row and is marked a gap.
#[must_use]
pub fn ticks_of(rows: &[Vec<f64>]) -> Vec<BapTick> {
    let mut ticks = TickReader::default();
    rows.iter().map_while(|r| ticks.next(r)).collect()
}

/// [`ticks_of`] one row at a time.
#[derive(Debug, Clone, Copy, Default)]
pub struct TickReader {
    last_t: Option<f64>,
}

impl TickReader {
    /// The tick of a row of [`FIT_COLUMNS`]; `None` from the first
    /// detached row on.
    pub fn next(&mut self, r: &[f64]) -> Option<BapTick> {
        if r.get(7) != Some(&0.0) || r.len() < 8 {
            return None;
        }
        let (t, dt) = (r[0], r[1]);
        let since = self.last_t.map_or(dt, |l| t - l);
        self.last_t = Some(t);
        let gap = since - dt > GAP_S;
        Some(BapTick {
            dt_s: if gap { since } else { dt },
            omega_cmd: r[2],
            f: [r[3], r[4], r[5], r[6]],
            gap,
        })
    }
}

/// A fit the parameters' own rules (those `PATCH /api/params` applies)
/// take, of the right sign, explaining at least [`MIN_R_SQUARED`].
///
/// # Errors
/// The first rule broken.
pub fn check_usable(fit: &BapFit) -> Result<(), FitRefusal> {
    for (field, value) in [("s_hat", fit.s_hat), ("b_hat", fit.b_hat)] {
        if let Some(Err(rule)) = numeric_param(field).map(|p| p.check(value)) {
            return Err(FitRefusal { field, rule });
        }
    }
    if fit.r_squared.is_finite() && fit.r_squared >= MIN_R_SQUARED {
        Ok(())
    } else {
        Err(FitRefusal {
            field: "r_squared",
            rule: R_SQUARED_RULE,
        })
    }
}

/// How many standard errors the applied ŝ, b̂ sit from their estimates,
/// on the safe side (docs/controller.md, "The safe side").
pub const SAFE_SIDE_SE: f64 = 2.0;

/// ŝ and b̂ moved to the safe side of the predictive barrier: ŝ up and b̂
/// down by [`SAFE_SIDE_SE`] standard errors, each kept in its envelope. A
/// ŝ set low loses what the law holds in the stiff-cup model while one set
/// high costs little; b̂ set high costs arcs, set low none
/// (docs/experiments.md, "Mis-set constants").
#[must_use]
pub fn safe_side(fit: &BapFit) -> (f64, f64) {
    let keep = |name: &str, v: f64| match numeric_param(name) {
        Some(p) => v.clamp(p.min, p.max),
        None => v,
    };
    let [s_se, b_se] = fit.standard_errors;
    (
        keep("s_hat", fit.s_hat + SAFE_SIDE_SE * s_se),
        keep("b_hat", fit.b_hat - SAFE_SIDE_SE * b_se),
    )
}

/// Reads a log CSV, fits ŝ, b̂ at `tau_hat` (or the grid's best τ̂ when
/// `None`) and checks the fit.
///
/// # Errors
/// A `tau_hat` out of its envelope (before anything is read), an
/// unreadable log, no fit, or a fit that breaks a rule.
pub fn fit_log(log: impl Read, tau_hat: Option<f64>) -> Result<LogFit, LogFitError> {
    if let Some(tau) = tau_hat
        && let Some(Err(rule)) = numeric_param("tau_hat").map(|p| p.check(tau))
    {
        return Err(LogFitError::TauHat(rule));
    }
    // One pass, one row held: a fit of an hour's log needs no more
    // memory than one of a minute's.
    let mut fitter = tau_hat.map_or_else(BapFitter::grid, BapFitter::at);
    let mut reader = TickReader::default();
    let mut ticks = 0;
    stream_columns(log, &FIT_COLUMNS, |row| match reader.next(row) {
        Some(tick) => {
            fitter.push(&tick);
            ticks += 1;
            true
        }
        None => false,
    })?;
    let fit = fitter.finish()?;
    check_usable(&fit).map_err(|refusal| LogFitError::Refused { fit, refusal })?;
    Ok(LogFit { fit, ticks })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fit(s_hat: f64, b_hat: f64, r_squared: f64) -> BapFit {
        BapFit {
            s_hat,
            b_hat,
            tau_hat: 0.1,
            samples: 100,
            r_squared,
            standard_errors: [10.0, 2.0],
        }
    }

    #[test]
    fn a_fit_is_usable_only_inside_the_envelopes_and_explaining_enough() {
        assert_eq!(check_usable(&fit(1500.0, 60.0, 0.99)), Ok(()));
        assert_eq!(
            check_usable(&fit(-5.0, 60.0, 0.99)).map_err(|r| r.field),
            Err("s_hat")
        );
        assert_eq!(
            check_usable(&fit(2e5, 60.0, 0.99)).map_err(|r| r.field),
            Err("s_hat")
        );
        assert_eq!(
            check_usable(&fit(1500.0, -19.5, 0.99)).map_err(|r| r.field),
            Err("b_hat")
        );
        assert_eq!(
            check_usable(&fit(1500.0, 60.0, 0.4)).map_err(|r| r.field),
            Err("r_squared")
        );
        assert_eq!(
            check_usable(&fit(1500.0, 60.0, f64::NAN)).map_err(|r| r.field),
            Err("r_squared")
        );
    }

    #[test]
    fn the_ticks_end_at_the_first_detached_row_and_mark_missing_rows() {
        let row = |t: f64, dt: f64, detached: f64| vec![t, dt, 0.1, 1.0, 2.0, 3.0, 4.0, detached];
        let rows = [
            row(0.0, 0.002, 0.0),
            row(0.002, 0.002, 0.0),
            // A late tick: its dt covers the 6 ms.
            row(0.008, 0.006, 0.0),
            // Two rows missing: 6 ms since the last, dt 2 ms.
            row(0.014, 0.002, 0.0),
            row(0.016, 0.002, 1.0),
            row(0.018, 0.002, 0.0),
        ];
        let ticks = ticks_of(&rows);
        assert_eq!(ticks.len(), 4);
        assert_eq!(ticks[0].f, [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            ticks.iter().map(|t| t.gap).collect::<Vec<_>>(),
            [false, false, false, true]
        );
        assert!((ticks[2].dt_s - 0.006).abs() < 1e-12);
        assert!((ticks[3].dt_s - 0.006).abs() < 1e-12, "{:?}", ticks[3]);
    }

    #[test]
    fn a_tau_hat_out_of_its_envelope_is_refused_before_reading() {
        // The log is never read: garbage is fine.
        let e = fit_log(&b"not a csv"[..], Some(0.001)).expect_err("tau");
        assert!(matches!(e, LogFitError::TauHat(_)), "{e}");
        assert!(e.to_string().contains("`tau_hat`"), "{e}");
        let e = fit_log(&b"time(sec),dt(sec)\n0,0.002\n"[..], Some(0.1)).expect_err("columns");
        assert!(e.to_string().contains("omega_z(rad/s)"), "{e}");
    }
}
