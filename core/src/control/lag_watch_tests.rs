//! The lag watch against core's fake Go1 at several lags, driven the way
//! the loop drives the real one: at each tick the state is read, then the
//! command is sent, and the record pairs the state with the command sent
//! the tick before.

use super::*;
use crate::go1::{FakeGo1, HIGH_LEVEL_FLAG, HighCmd};

const DT: f64 = 0.002;

/// A deterministic noise in [−1, 1) (a reported velocity is not clean).
fn noise(k: u64) -> f64 {
    let z = k.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ (k >> 7);
    let z = z.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// Square waves on all three axes at different periods.
fn square(t: f64, period: f64, amplitude: f64) -> f64 {
    if (t / period).fract() < 0.5 {
        amplitude
    } else {
        -amplitude
    }
}

struct Drive {
    robot: FakeGo1,
    watch: LagWatch,
    sent: [f64; 3],
    k: u64,
}

impl Drive {
    fn new(time_constant_s: f64) -> Self {
        Self {
            robot: FakeGo1::new(time_constant_s),
            watch: LagWatch::new(),
            sent: [0.0; 3],
            k: 0,
        }
    }

    /// Runs `seconds` of ticks commanding `command(t)`; `noise_amplitude`
    /// on every reported axis; every 50th tick is 2 ms late (dt 4 ms).
    fn run(&mut self, seconds: f64, noise_amplitude: f64, command: impl Fn(f64) -> [f64; 3]) {
        let mut t = self.k as f64 * DT;
        let end = t + seconds;
        while t < end {
            let dt = if self.k % 50 == 49 { 2.0 * DT } else { DT };
            t += dt;
            self.k += 1;
            let state = self.robot.step(t);
            let mut reported = [
                f64::from(state.velocity_m_per_s[0]),
                f64::from(state.velocity_m_per_s[1]),
                f64::from(state.yaw_speed_rad_per_s),
            ];
            for (i, v) in reported.iter_mut().enumerate() {
                *v += noise_amplitude * noise(self.k * 3 + i as u64);
            }
            self.watch.push(&LagSample {
                dt_s: dt,
                commanded: self.sent,
                reported,
                state_age_s: Some(0.0),
            });
            let u = command(t);
            let [vx, vy, wz] = u.map(|x| x as f32);
            self.robot
                .on_cmd(&HighCmd::walk(vx, vy, wz, HIGH_LEVEL_FLAG), t);
            self.sent = u;
        }
    }
}

fn turning(t: f64) -> [f64; 3] {
    [
        square(t, 1.4, 0.3),
        square(t, 1.8, 0.15),
        square(t, 1.0, 0.6),
    ]
}

#[test]
fn the_lag_is_measured_within_ten_percent_at_several_lags() {
    for tau in [0.05, 0.1, 0.2, 0.3] {
        let mut d = Drive::new(tau);
        d.run(8.0, 0.01, turning);
        let e = d.watch.estimate();
        for (axis, a) in e.axes.iter().enumerate() {
            assert_eq!(a.status, LagStatus::Measured, "τ {tau} axis {axis}: {a:?}");
            let lag = a.lag_s.expect("measured");
            // One tick of the loop's order (the command reaches the robot
            // a tick after the state it answers) is in the measurement.
            assert!(
                (lag - tau).abs() < 0.1 * tau + DT,
                "τ {tau} axis {axis}: measured {lag}"
            );
        }
        assert_eq!(LagReport::judge(&e, tau).warning, None, "τ {tau}");
    }
}

#[test]
fn a_tau_hat_far_from_the_lag_warns_on_the_right_side() {
    let mut d = Drive::new(0.3);
    d.run(8.0, 0.01, turning);
    let e = d.watch.estimate();
    let short = LagReport::judge(&e, 0.1);
    assert_eq!(short.warning, Some(LagWarning::TauHatTooShort), "{short:?}");
    assert!(short.measured_s.is_some_and(|m| (m - 0.3).abs() < 0.03));
    let long = LagReport::judge(&e, 0.6);
    assert_eq!(long.warning, Some(LagWarning::TauHatTooLong), "{long:?}");
    // Within the tolerance (25 % of τ̂ = 0.075 s) either way.
    assert_eq!(LagReport::judge(&e, 0.25).warning, None);
    assert_eq!(LagReport::judge(&e, 0.36).warning, None);
}

#[test]
fn the_tolerance_is_a_quarter_of_tau_hat_but_never_under_20_ms() {
    let measured = |lag: f64| LagEstimate {
        axes: [
            LagAxis::default(),
            LagAxis::default(),
            LagAxis {
                segments: MIN_SEGMENTS,
                status: LagStatus::Measured,
                lag_s: Some(lag),
            },
        ],
    };
    let r = LagReport::judge(&measured(0.1), 0.1);
    assert!((r.tolerance_s - 0.025).abs() < 1e-12);
    assert_eq!(LagReport::judge(&measured(0.124), 0.1).warning, None);
    assert_eq!(
        LagReport::judge(&measured(0.126), 0.1).warning,
        Some(LagWarning::TauHatTooShort)
    );
    let small = LagReport::judge(&measured(0.029), 0.01);
    assert!((small.tolerance_s - 0.02).abs() < 1e-12);
    assert_eq!(small.warning, None);
    assert_eq!(
        LagReport::judge(&measured(0.031), 0.01).warning,
        Some(LagWarning::TauHatTooShort)
    );
}

#[test]
fn standing_or_steady_walking_does_not_excite_it() {
    let mut d = Drive::new(0.1);
    d.run(5.0, 0.01, |_| [0.0; 3]);
    let e = d.watch.estimate();
    assert!(e.axes.iter().all(|a| a.segments == 0), "{e:?}");
    assert_eq!(
        LagReport::judge(&e, 0.1),
        LagReport {
            tolerance_s: 0.025,
            tau_hat_s: 0.1,
            ..LagReport::default()
        }
    );
    // Walking steadily: only the first second's rise is excited.
    d.run(1.0, 0.0, |_| [0.4, 0.0, 0.5]);
    let after_rise = d.watch.estimate().axes.map(|a| a.segments);
    d.run(4.0, 0.01, |_| [0.4, 0.0, 0.5]);
    assert_eq!(d.watch.estimate().axes.map(|a| a.segments), after_rise);
}

#[test]
fn a_robot_that_does_not_walk_is_not_tracking() {
    let mut watch = LagWatch::new();
    for k in 0..4000u64 {
        let t = k as f64 * DT;
        watch.push(&LagSample {
            dt_s: DT,
            commanded: turning(t),
            reported: [0.005 * noise(k); 3],
            state_age_s: Some(0.0),
        });
    }
    let r = LagReport::judge(&watch.estimate(), 0.1);
    assert_eq!(r.axes[2].status, LagStatus::NotTracking, "{r:?}");
    assert_eq!(r.warning, Some(LagWarning::NotTracking));
    assert_eq!(r.measured_s, None);
}

#[test]
fn stale_or_missing_states_and_bad_values_break_segments_only() {
    let mut d = Drive::new(0.1);
    d.run(6.0, 0.0, turning);
    let before = d.watch;
    for bad in [
        LagSample {
            state_age_s: None,
            ..LagSample::default()
        },
        LagSample {
            dt_s: DT,
            state_age_s: Some(0.05),
            commanded: [1.0; 3],
            ..LagSample::default()
        },
        LagSample {
            dt_s: DT,
            state_age_s: Some(0.0),
            reported: [f64::NAN; 3],
            ..LagSample::default()
        },
    ] {
        for _ in 0..100 {
            d.watch.push(&bad);
        }
        assert_eq!(d.watch.estimate(), before.estimate(), "{bad:?}");
    }
}
