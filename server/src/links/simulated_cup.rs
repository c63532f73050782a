//! The stand-in cup's physics, such as it is: the person's pull and yaw
//! moment become chamber forces (DESIGN §7 (i), (ii)), and the forces become
//! the pressures the Teensy would print, through the inverse of the
//! calibration (DESIGN §4).

use serde::{Deserialize, Serialize};
use tandem_core::mighty::{Calibration, CupGeometry, Pressures};

/// p_v while the object is held (below the 500 threshold, in the range the
/// authors' bias fits cover).
pub const HELD_VACUUM_PRESSURE: f64 = 300.0;
/// p_v once the vacuum is lost (above the threshold).
pub const LOST_VACUUM_PRESSURE: f64 = 800.0;

/// What the person does to the cup.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CupInput {
    /// Pull away from the robot along its x axis, N (negative: push).
    pub pull_n: f64,
    /// Yaw moment about the cup, N·m (positive: counter-clockwise).
    pub turn_nm: f64,
    /// Explicit chamber forces f_1..f_4, N; when set, replaces pull and turn.
    pub chamber_forces_n: Option<[f64; 4]>,
    /// The object is off: p_v reads above the threshold and forces vanish.
    pub vacuum_lost: bool,
}

/// A cup that turns [`CupInput`] into raw pressures, with optional noise.
#[derive(Debug, Clone)]
pub struct SimulatedCup {
    calibration: Calibration,
    b_m: f64,
    noise_pressure: f64,
    rng_state: u64,
}

impl SimulatedCup {
    /// A cup read through `calibration`, with uniform noise of ±`noise_pressure`/2
    /// on every pressure, seeded by `seed`.
    #[must_use]
    pub fn new(calibration: Calibration, noise_pressure: f64, seed: u64) -> Self {
        Self {
            calibration,
            b_m: CupGeometry::default().b_m,
            noise_pressure,
            rng_state: seed.max(1),
        }
    }

    /// Chamber forces (N, compression positive): a pull puts all four in
    /// equal tension, f_i = −pull/4; a yaw moment τ adds +τ/(2b) to the left
    /// chambers P1, P4 and −τ/(2b) to P2, P3 (DESIGN §7). Through the
    /// default wrench map this gives u_h = [pull, 0, τ].
    #[must_use]
    pub fn chamber_forces(&self, input: &CupInput) -> [f64; 4] {
        if input.vacuum_lost {
            return [0.0; 4];
        }
        if let Some(f) = input.chamber_forces_n {
            return f;
        }
        let base = -input.pull_n / 4.0;
        let turn = input.turn_nm / (2.0 * self.b_m);
        [base + turn, base - turn, base - turn, base + turn]
    }

    /// The pressures the sensor would read: p_v from the vacuum state and
    /// p_i = a_i p_v + b_i + f_i / c, plus noise.
    pub fn pressures(&mut self, input: &CupInput) -> Pressures {
        let cal = self.calibration;
        let vacuum = if input.vacuum_lost {
            LOST_VACUUM_PRESSURE
        } else {
            HELD_VACUUM_PRESSURE
        };
        let forces = self.chamber_forces(input);
        let chambers = std::array::from_fn(|i| {
            cal.a[i] * vacuum + cal.b[i] + forces[i] / cal.c + self.noise()
        });
        Pressures {
            chambers,
            vacuum: vacuum + self.noise(),
        }
    }

    /// Uniform noise in ±noise/2 (xorshift64: deterministic, no RNG crate).
    fn noise(&mut self) -> f64 {
        if self.noise_pressure == 0.0 {
            return 0.0;
        }
        let mut x = self.rng_state;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.rng_state = x;
        #[allow(clippy::cast_precision_loss)]
        let unit = (x >> 11) as f64 / (1u64 << 53) as f64;
        self.noise_pressure * (unit - 0.5)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::mighty::WrenchMap;

    #[test]
    fn pull_and_turn_give_that_wrench_back() {
        let cal = Calibration::default();
        let mut cup = SimulatedCup::new(cal, 0.0, 1);
        let input = CupInput {
            // Every chamber outside the ±5 dead-zone: base −5 N, turn ±1.8 N.
            pull_n: 20.0,
            turn_nm: 0.1,
            ..CupInput::default()
        };
        let f = cal.chamber_forces(&cup.pressures(&input));
        let u_h = WrenchMap::default().apply(&f);
        assert!((u_h[0] - 20.0).abs() < 1e-9, "{u_h:?}");
        assert!(u_h[1].abs() < 1e-9);
        assert!((u_h[2] - 0.1).abs() < 1e-9, "{u_h:?}");
        assert!(!cal.vacuum_lost(&cup.pressures(&input)));
    }

    #[test]
    fn lost_vacuum_reads_above_threshold_with_no_force() {
        let cal = Calibration::default();
        let mut cup = SimulatedCup::new(cal, 1.0, 7);
        let input = CupInput {
            pull_n: 30.0,
            vacuum_lost: true,
            ..CupInput::default()
        };
        let p = cup.pressures(&input);
        assert!(cal.vacuum_lost(&p));
        assert_eq!(cal.chamber_forces(&p), [0.0; 4]);
    }
}
