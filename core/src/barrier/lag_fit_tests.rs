//! The lag fit against core's model of the Go1 ([`FakeGo1`], an exact
//! first-order lag, the stand-in `tandem fake-go1` runs), driven as the
//! guided calibration drives the robot: a back-and-forth turn through the
//! manual drive's ramp.

use super::*;
use crate::go1::{FakeGo1, HIGH_LEVEL_FLAG, HighCmd};

const DT: f64 = 0.002;

/// The drive: ±`rate` rad/s reversed every `half_period_s`, each step
/// ramped at the drive's 2 rad/s² (`[drive] accel_yaw`), for `seconds`.
fn back_and_forth(rate: f64, half_period_s: f64, seconds: f64) -> impl FnMut(f64) -> f64 {
    let mut omega = 0.0f64;
    move |t: f64| {
        if t >= seconds {
            return 0.0;
        }
        let sign = if ((t / half_period_s) as u64).is_multiple_of(2) {
            1.0
        } else {
            -1.0
        };
        let step = 2.0 * DT;
        omega += (sign * rate - omega).clamp(-step, step);
        omega
    }
}

/// Runs `FakeGo1` with lag `tau` under `drive` for `seconds` (plus 1 s at
/// rest), reading its HighState at each tick before sending the tick's
/// command (as the go1 backend does), the heading disturbed by `wobble`.
fn drive_robot(
    tau: f64,
    seconds: f64,
    mut drive: impl FnMut(f64) -> f64,
    wobble: impl Fn(f64) -> f64,
) -> Vec<LagTick> {
    let mut robot = FakeGo1::new(tau);
    let n = ((seconds + 1.0) / DT).round() as u32;
    let mut ticks = Vec::new();
    for k in 0..n {
        let t = f64::from(k) * DT;
        let state = robot.step(t);
        let cmd = drive(t);
        ticks.push(LagTick {
            dt_s: DT,
            gap: false,
            omega_cmd: cmd,
            heading_rad: f64::from(state.imu.rpy_rad[2]) + wobble(t),
        });
        robot.on_cmd(&HighCmd::walk(0.0, 0.0, cmd as f32, HIGH_LEVEL_FLAG), t);
    }
    ticks
}

fn still(_: f64) -> f64 {
    0.0
}

#[test]
fn the_fit_finds_the_fake_robots_lag_at_several_lags() {
    for tau in [0.05, 0.1, 0.15, 0.3, 0.5] {
        let ticks = drive_robot(tau, 12.0, back_and_forth(0.5, 1.0, 12.0), still);
        let fit = fit_lag(&ticks).expect("a back-and-forth drive");
        // Within 3 % and 2 ms: the HighState read at a tick answers the
        // command of the tick before (one tick of delay, which the
        // controller sees too), the controller's Euler model differs from
        // the fake's exact lag by half a tick.
        assert!(
            (fit.tau_hat_s - tau).abs() < 0.03 * tau + 0.002,
            "τ {tau}: {:?}",
            (fit.tau_hat_s, fit.spread_s, fit.r_squared)
        );
        assert!(fit.r_squared > 0.99, "{tau}: {}", fit.r_squared);
        assert!((fit.gain - 1.0).abs() < 0.02, "{tau}: gain {}", fit.gain);
        assert!(fit.segments.len() >= 10, "{:?}", fit.segments);
        assert!(fit.spread_s < 0.05 * tau, "{tau}: spread {}", fit.spread_s);
        assert!(fit.tau_safe_s >= fit.tau_hat_s);
        assert!(fit.tau_safe_s <= fit.tau_hat_s + 2.0 * fit.standard_error_s + 1e-12);
        assert!(!fit.curve.is_empty() && fit.curve.len() <= MAX_CURVE_POINTS);
    }
}

/// The curve is the fit's: the fitted rate follows the measured one, and
/// lags the command.
#[test]
fn the_curve_shows_the_fit_against_the_measurement() {
    let ticks = drive_robot(0.2, 10.0, back_and_forth(0.5, 1.0, 10.0), still);
    let fit = fit_lag(&ticks).expect("fit");
    let worst = fit
        .curve
        .iter()
        .map(|p| (p.fitted - p.measured).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.02, "fitted against measured: {worst} rad/s");
    let lagging = fit
        .curve
        .iter()
        .map(|p| (p.commanded - p.measured).abs())
        .fold(0.0, f64::max);
    assert!(lagging > 0.2, "the robot lags the command: {lagging}");
}

/// A trot's yaw wobble (±0.01 rad at 2.5 Hz, a Go1's step rhythm) on the
/// heading: τ̂ still within 10 %, and the spread says how sure it is.
#[test]
fn a_wobbling_heading_widens_the_spread_not_the_error() {
    let wobble = |t: f64| 0.01 * (std::f64::consts::TAU * 2.5 * t).sin();
    let clean = fit_lag(&drive_robot(
        0.15,
        16.0,
        back_and_forth(0.5, 1.0, 16.0),
        still,
    ))
    .expect("clean");
    let fit = fit_lag(&drive_robot(
        0.15,
        16.0,
        back_and_forth(0.5, 1.0, 16.0),
        wobble,
    ))
    .expect("wobbling");
    assert!((fit.tau_hat_s / 0.15 - 1.0).abs() < 0.1, "{fit:?}");
    assert!(
        fit.spread_s > clean.spread_s,
        "{} against {}",
        fit.spread_s,
        clean.spread_s
    );
}

#[test]
fn a_drive_that_does_not_reverse_is_refused() {
    // One way only, for 10 s.
    let ticks = drive_robot(0.15, 10.0, back_and_forth(0.5, 100.0, 10.0), still);
    assert_eq!(
        fit_lag(&ticks).map(|f| f.tau_hat_s),
        Err(LagFitError::NotExcited { reversals: 0 })
    );
    let short = drive_robot(0.15, 2.0, back_and_forth(0.5, 0.5, 2.0), still);
    assert!(matches!(fit_lag(&short), Err(LagFitError::TooShort { .. })));
}

/// A robot that stands (shadow mode sends it stand; so does a robot
/// driven by another client) while the log says it was turned.
#[test]
fn a_robot_that_did_not_follow_is_refused() {
    let mut drive = back_and_forth(0.5, 1.0, 10.0);
    let ticks: Vec<LagTick> = (0..5500u32)
        .map(|k| LagTick {
            dt_s: DT,
            gap: false,
            omega_cmd: drive(f64::from(k) * DT),
            heading_rad: 0.3,
        })
        .collect();
    let e = fit_lag(&ticks).expect_err("standing");
    assert!(
        matches!(e, LagFitError::NoResponse { gain } if gain.abs() < 0.01),
        "{e}"
    );
}

/// A heading that is noise: the model explains little.
#[test]
fn a_disturbed_drive_is_refused() {
    let noise = |t: f64| 0.3 * (37.0 * t).sin() * (5.1 * t).cos();
    let ticks = drive_robot(0.15, 10.0, back_and_forth(0.5, 1.0, 10.0), noise);
    let e = fit_lag(&ticks).expect_err("noise");
    assert!(
        matches!(
            e,
            LagFitError::PoorFit { .. } | LagFitError::NoResponse { .. }
        ),
        "{e}"
    );
}

/// Records missing in bursts (a recorder on a starved machine): the gap
/// is carried on the last command and the fit still finds the lag.
#[test]
fn a_drive_with_gaps_still_gives_its_lag() {
    let all = drive_robot(0.15, 12.0, back_and_forth(0.5, 1.0, 12.0), still);
    let mut kept = Vec::new();
    let mut missing_s = 0.0;
    for (i, t) in all.iter().enumerate() {
        if (200..230).contains(&(i % 900)) {
            missing_s += t.dt_s;
            continue;
        }
        kept.push(LagTick {
            dt_s: t.dt_s + missing_s,
            gap: missing_s > 0.0,
            ..*t
        });
        missing_s = 0.0;
    }
    let fit = fit_lag(&kept).expect("fit");
    assert!((fit.tau_hat_s / 0.15 - 1.0).abs() < 0.05, "{fit:?}");
}

/// The heading an IMU reports wraps at ±π: a drive across it fits as
/// well as one that does not.
#[test]
fn a_heading_across_pi_is_unwrapped() {
    let mut ticks = drive_robot(0.15, 10.0, back_and_forth(0.5, 1.0, 10.0), still);
    for t in &mut ticks {
        let h = t.heading_rad + std::f64::consts::PI - 0.1;
        t.heading_rad = h.sin().atan2(h.cos());
    }
    let fit = fit_lag(&ticks).expect("fit");
    assert!((fit.tau_hat_s / 0.15 - 1.0).abs() < 0.03, "{fit:?}");
}
