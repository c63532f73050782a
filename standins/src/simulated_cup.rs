//! The stand-in cup: the person's pull and yaw moment become chamber forces
//! through the simulator's own cup model ([`tandem_core::sim::cup`],
//! DESIGN §7 (i), (ii)) — one model of the cup, not a second copy — and
//! the forces become the pressures the Teensy would print, through the
//! inverse of the calibration (DESIGN §4). Only that last step, the
//! sensor's side, is the stand-in's own.

use serde::{Deserialize, Serialize};
use tandem_core::mighty::{Calibration, Pressures};
use tandem_core::sim::cup;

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
            noise_pressure,
            rng_state: seed.max(1),
        }
    }

    /// Chamber forces (N, compression positive): the simulator's
    /// [`cup::chamber_forces`] of the pull along body x and the yaw moment
    /// (no pitch couple): every chamber −pull/4, ±τ/(2b) on the left/right
    /// chambers (DESIGN §7). Through the default wrench map this gives
    /// u_h = [pull, 0, τ]. Explicit forces replace both; a lost vacuum
    /// carries none.
    #[must_use]
    pub fn chamber_forces(&self, input: &CupInput) -> [f64; 4] {
        if input.vacuum_lost {
            return [0.0; 4];
        }
        if let Some(f) = input.chamber_forces_n {
            return f;
        }
        cup::chamber_forces(input.pull_n, input.turn_nm, 0.0)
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
    fn the_stand_in_feels_the_simulators_cup() {
        // One cup model: the forces the stand-in prints are the ones the
        // simulator's cup gives the same load, bit for bit.
        let cup = SimulatedCup::new(Calibration::default(), 0.0, 1);
        for (pull, turn) in [(20.0, 0.1), (-7.5, -0.3), (0.0, 0.0), (55.0, 1.2)] {
            let input = CupInput {
                pull_n: pull,
                turn_nm: turn,
                ..CupInput::default()
            };
            assert_eq!(
                cup.chamber_forces(&input),
                cup::chamber_forces(pull, turn, 0.0),
                "pull {pull}, turn {turn}"
            );
        }
        let explicit = CupInput {
            chamber_forces_n: Some([1.0, 2.0, 3.0, 4.0]),
            pull_n: 9.0,
            ..CupInput::default()
        };
        assert_eq!(cup.chamber_forces(&explicit), [1.0, 2.0, 3.0, 4.0]);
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
