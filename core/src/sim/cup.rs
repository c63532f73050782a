//! The object on the MIGHTY cup (DESIGN §7): how the person's force at the
//! object's far end becomes the four chamber forces, when the vacuum lets
//! go, and the sensor that samples the chambers at its own rate and holds.
//!
//! The object is a rigid bar on the robot's x axis, `lever_m` long from the
//! cup to the person's hand. A force (F_x, F_y) in {B} at its end reaches
//! the cup as the same force plus the yaw moment τ = lever · F_y (+ any
//! moment the hand adds). The chambers only feel the normal load and the
//! yaw moment (the shear F_y is carried by the rubber, unsensed): every
//! chamber takes −F_x/4 (pulling away, F_x > 0, is tension: property (i)),
//! and τ is carried as a couple, +τ/(2b) on the left chambers P1, P4 and
//! −τ/(2b) on the right ones P2, P3 (property (ii)). Turning the robot by
//! +Δθ against a still hand swings the end left of the hand, the hand pulls
//! it back (F_y < 0, τ < 0), so f moves along [−1, 1, 1, −1]Δθ (property
//! (iii), the sign of the paper's ∂f/∂θ = βκ[−1, 1, 1, −1]).
//! [`crate::mighty::WrenchMap`] reads these forces back as u_h = [F_x, 0, τ].

use serde::{Deserialize, Serialize};

/// Sign of each chamber's share of a yaw moment: P1 (+,+) and P4 (−,+) sit
/// on the left (+y of {B}), P2 (+,−) and P3 (−,−) on the right (DESIGN §4).
pub const CHAMBER_YAW_SIGNS: [f64; 4] = [1.0, -1.0, -1.0, 1.0];

/// Sign of each chamber's share of a nose-down pitch moment: sensor x is
/// body −z (R_bs, DESIGN §4), so P1, P2 (x = +a/2) are the lower chambers
/// (compressed) and P3, P4 the upper ones (in tension).
pub const CHAMBER_PITCH_SIGNS: [f64; 4] = [1.0, 1.0, -1.0, -1.0];

/// Chamber spacing b (m) across the cup (DESIGN §4), the arm of the yaw couple.
pub const CHAMBER_SPACING_M: f64 = 0.028;

/// Chamber spacing a (m) up the cup (DESIGN §4), the arm of the pitch couple.
pub const CHAMBER_HEIGHT_SPACING_M: f64 = 0.025;

/// The load at the cup of a force `force_body_n` = [F_x, F_y] (N, {B})
/// applied `lever_m` ahead of it, plus a moment `tau_hand_nm` (N·m) of the
/// hand itself: `(F_x, τ)` with τ = lever · F_y + τ_hand (the moment about
/// the cup's z axis, the only one the chambers resolve besides F_x).
#[must_use]
pub fn load_at_cup(force_body_n: [f64; 2], tau_hand_nm: f64, lever_m: f64) -> (f64, f64) {
    (force_body_n[0], lever_m * force_body_n[1] + tau_hand_nm)
}

/// Chamber forces f_i (N, compression positive) of a pull `fx_n` along body
/// x, a yaw moment `tau_nm` about the cup and a nose-down pitch moment
/// `pitch_nm`: f_i = −F_x/4 + s_i τ/(2b) + q_i M_p/(2a). The pitch couple
/// is invisible in u_h (it maps to τ_y of {B}, which Λ drops).
#[must_use]
pub fn chamber_forces(fx_n: f64, tau_nm: f64, pitch_nm: f64) -> [f64; 4] {
    let yaw = tau_nm / (2.0 * CHAMBER_SPACING_M);
    let pitch = pitch_nm / (2.0 * CHAMBER_HEIGHT_SPACING_M);
    std::array::from_fn(|i| {
        -0.25 * fx_n + CHAMBER_YAW_SIGNS[i] * yaw + CHAMBER_PITCH_SIGNS[i] * pitch
    })
}

/// The holding criterion (paper eq. holding_criterion) as physics: the
/// vacuum lets go once any chamber is below `detach_force_n`.
#[must_use]
pub fn lets_go(f: &[f64; 4], detach_force_n: f64) -> bool {
    f.iter().any(|fi| *fi < detach_force_n)
}

/// The cup's sensor: samples the chamber forces at `rate_hz` on the grid
/// t = n / rate_hz (from t = 0) and holds the last sample in between, like
/// the paper's 10 Hz MIGHTY read by a 2 ms loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sensor {
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// Readings within ±this (N) are 0 (the firmware's dead-zone).
    pub dead_zone_n: f64,
    /// The held sample (N).
    pub held_n: [f64; 4],
    /// Index n of the next sample, due at n / rate_hz.
    pub next_index: u64,
}

/// Slack (s) when deciding that a sample is due at a tick's time.
pub const SAMPLE_SLACK_S: f64 = 1e-9;

impl Sensor {
    /// A sensor that has taken no sample yet (it holds zeros).
    #[must_use]
    pub fn new(rate_hz: f64, dead_zone_n: f64) -> Self {
        Self {
            rate_hz,
            dead_zone_n,
            held_n: [0.0; 4],
            next_index: 0,
        }
    }

    /// Takes a sample of `f_n` now, off the grid, keeping the schedule
    /// (the world was placed by hand: the sensor reads the new situation).
    pub fn force_sample(&mut self, f_n: &[f64; 4]) {
        let dz = self.dead_zone_n;
        self.held_n = f_n.map(|x| if x.abs() <= dz { 0.0 } else { x });
    }

    /// At time `t_s`, takes a sample of `f_n` if one is due and returns
    /// whether it did. Samples missed by a long step are skipped, not
    /// replayed: the next one is the first grid point after `t_s`.
    pub fn update(&mut self, t_s: f64, f_n: &[f64; 4]) -> bool {
        // sample indices stay far below 2⁵³
        let due_s = self.next_index as f64 / self.rate_hz;
        if t_s + SAMPLE_SLACK_S < due_s {
            return false;
        }
        self.force_sample(f_n);
        // Index of the first grid point strictly after t_s.
        let passed = ((t_s + SAMPLE_SLACK_S) * self.rate_hz).floor();
        let next = if passed.is_finite() && passed >= 0.0 {
            (passed as u64).saturating_add(1)
        } else {
            self.next_index.saturating_add(1)
        };
        self.next_index = next.max(self.next_index.saturating_add(1));
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mighty::WrenchMap;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn property_i_pulling_away_puts_every_chamber_in_tension() {
        for pull in [0.1, 5.0, 80.0] {
            let f = chamber_forces(pull, 0.0, 0.0);
            assert!(f.iter().all(|fi| *fi < 0.0), "{f:?}");
            // And pushing compresses them all.
            assert!(chamber_forces(-pull, 0.0, 0.0).iter().all(|fi| *fi > 0.0));
        }
    }

    #[test]
    fn property_ii_a_yaw_moment_loads_left_and_unloads_right() {
        let tau = 0.7;
        let base = chamber_forces(8.0, 0.0, 0.2);
        let f = chamber_forces(8.0, tau, 0.2);
        let d = tau / (2.0 * CHAMBER_SPACING_M);
        let expect = [d, -d, -d, d];
        for i in 0..4 {
            assert!(close(f[i] - base[i], expect[i]), "chamber {i}: {f:?}");
        }
    }

    #[test]
    fn the_wrench_map_reads_the_load_back() {
        let map = WrenchMap::default();
        let (fx, tau) = load_at_cup([12.0, -3.0], 0.25, 0.6);
        assert!(close(tau, -1.55));
        let u = map.apply(&chamber_forces(fx, tau, 0.0));
        assert!((u[0] - 12.0).abs() < 1e-12, "{u:?}");
        assert!(u[1].abs() < 1e-12);
        assert!((u[2] - tau).abs() < 1e-12);
        // The weight's pitch couple changes the chambers, not u_h.
        let pitched = chamber_forces(fx, tau, 0.3);
        assert!((pitched[2] - chamber_forces(fx, tau, 0.0)[2] + 6.0).abs() < 1e-12);
        let v = map.apply(&pitched);
        for j in 0..3 {
            assert!((u[j] - v[j]).abs() < 1e-12, "{u:?} vs {v:?}");
        }
    }

    #[test]
    fn pitch_couple_follows_the_sensor_mounting() {
        // The pitch couple is a torque about body y: Γ_bs maps it there.
        let geo = crate::mighty::CupGeometry::default();
        let f = chamber_forces(0.0, 0.0, 1.0);
        let fb = geo.body_from_sensor_wrench() * geo.sensor_wrench(&f);
        assert!(fb[0].abs() < 1e-12 && fb[5].abs() < 1e-12, "{fb}");
        // s·Γ F_s is the load on the cup: +1 N·m about body y (x forward,
        // z up) is nose down, the moment of a weight ahead of the cup.
        let load = crate::mighty::HUMAN_WRENCH_SIGN * fb[4];
        assert!((load - 1.0).abs() < 1e-12, "{fb}");
    }

    #[test]
    fn spacing_is_the_cup_geometry_of_design_4() {
        let b = crate::mighty::CupGeometry::default().b_m;
        assert!(close(
            CHAMBER_HEIGHT_SPACING_M,
            crate::mighty::CupGeometry::default().a_m
        ));
        assert!(close(CHAMBER_SPACING_M, b));
    }

    #[test]
    fn detachment_is_strictly_below_the_limit() {
        assert!(!lets_go(&[-48.0, 0.0, 0.0, 0.0], -48.0));
        assert!(lets_go(&[-10.0, -48.01, 0.0, 0.0], -48.0));
    }

    #[test]
    fn sensor_samples_on_its_grid_and_holds() {
        let mut s = Sensor::new(10.0, 0.0);
        let mut taken = Vec::new();
        for k in 0..=250u32 {
            let t = f64::from(k) * 0.002;
            let f = [t; 4];
            if s.update(t, &f) {
                taken.push(k);
            }
            // Between samples the held value is the last sample's.
            let last = f64::from(*taken.last().expect("one at t = 0")) * 0.002;
            assert!(close(s.held_n[0], last));
        }
        assert_eq!(taken, vec![0, 50, 100, 150, 200, 250]);
        // A long gap skips samples instead of bunching them.
        assert!(s.update(0.93, &[1.0; 4]));
        assert!(!s.update(0.95, &[2.0; 4]));
        assert!(s.update(1.0, &[3.0; 4]));
        // 500 Hz on a 2 ms grid: every tick.
        let mut fast = Sensor::new(500.0, 0.0);
        let n = (0..100u32)
            .filter(|k| fast.update(f64::from(*k) * 0.002, &[0.0; 4]))
            .count();
        assert_eq!(n, 100);
    }

    #[test]
    fn dead_zone_zeroes_small_readings() {
        let mut s = Sensor::new(10.0, 2.0);
        s.update(0.0, &[1.5, -2.0, 2.5, -30.0]);
        assert_eq!(s.held_n, [0.0, 0.0, 2.5, -30.0]);
    }
}
