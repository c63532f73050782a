//! The second person-and-cup model (`person_model:
//! "damped_end"`): a person who damps the *absolute* velocity of the
//! object's end, holding a rigid bar on a cup that is stiff in yaw.
//!
//! The default model (`"arm"`, [`super::person::arm_force`]) keeps the
//! object on the robot's x axis and lets the arm's spring and damper act on
//! the error to the hand reference, so the chambers feel the person only
//! through the arm. Here the bar has an angle ψ of its own (world frame,
//! from the cup point c to the end e = c + L·[cos ψ, sin ψ], L = lever):
//!
//! - the person: F = K (h − e) − D ė (world), ė = ċ + L ψ̇ n,
//!   n = [−sin ψ, cos ψ] (no ḣ: the person damps the end's own motion);
//! - the cup: a yaw spring between bar and robot, τ = k_c (ψ − θ), with
//!   k_c = 2b·s_c so the chambers move by s_c (N/rad, ~1.5 kN/rad) per
//!   radian of heading: f_i = −F_x/4 + s_i τ/(2b) as in [`super::cup`];
//! - the bar is massless: its moment about the cup balances, L (F·n) = τ,
//!   which fixes ψ̇ = [K (h − c)·n − D ċ·n − k_c (ψ − θ)/L] / (D L).
//!
//! The stiff term is stepped implicitly (its time constant D L²/k_c is a
//! few milliseconds for a firm cup), the rest explicitly on the 2 ms grid.

use super::person::HandReference;

/// What the person and the cup exert after one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EndLoad {
    /// The object's end e (m, world).
    pub end_m: [f64; 2],
    /// The person's force F on the end (N, {B}).
    pub force_body_n: [f64; 2],
    /// The bar's yaw moment on the cup τ = k_c (ψ − θ) (N·m).
    pub tau_cup_nm: f64,
}

/// The model's constants, from the scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedEnd {
    /// K (N/m).
    pub stiffness_n_per_m: f64,
    /// D (N·s/m), > 0.
    pub damping_ns_per_m: f64,
    /// L (m), > 0.
    pub lever_m: f64,
    /// s_c (N/rad): chamber force per radian of bar-to-robot angle.
    pub cup_yaw_stiffness_n_per_rad: f64,
}

/// The cup point c and its velocity ċ (world), and the robot's heading θ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CupMotion {
    /// c (m).
    pub position_m: [f64; 2],
    /// ċ (m/s).
    pub velocity_m_per_s: [f64; 2],
    /// θ (rad).
    pub heading_rad: f64,
}

impl DampedEnd {
    /// k_c = 2b·s_c (N·m/rad): the cup's yaw stiffness.
    #[must_use]
    pub fn cup_yaw_stiffness_nm_per_rad(&self) -> f64 {
        2.0 * super::cup::CHAMBER_SPACING_M * self.cup_yaw_stiffness_n_per_rad
    }

    /// Steps the bar's angle `psi_rad` over `dt_s` (0: no motion, only
    /// the forces of the current state) toward the hand `hand` and returns
    /// the load.
    #[must_use]
    pub fn step(
        &self,
        hand: &HandReference,
        cup: &CupMotion,
        psi_rad: &mut f64,
        dt_s: f64,
    ) -> EndLoad {
        let (k, d, l) = (self.stiffness_n_per_m, self.damping_ns_per_m, self.lever_m);
        let kc = self.cup_yaw_stiffness_nm_per_rad();
        let psi0 = *psi_rad;
        let (sin0, cos0) = psi0.sin_cos();
        let n0 = [-sin0, cos0];
        let c = cup.position_m;
        let cv = cup.velocity_m_per_s;
        let to_hand = [hand.position_m[0] - c[0], hand.position_m[1] - c[1]];
        // The explicit part of D L ψ̇, then the stiff cup implicitly.
        let a = k * dot(to_hand, n0) - d * dot(cv, n0);
        let psi1 = if dt_s > 0.0 {
            (psi0 + dt_s / (d * l) * (a + kc * cup.heading_rad / l))
                / (1.0 + dt_s * kc / (d * l * l))
        } else {
            psi0
        };
        let psi_rate = if dt_s > 0.0 {
            (psi1 - psi0) / dt_s
        } else {
            (a - kc * (psi0 - cup.heading_rad) / l) / (d * l)
        };
        *psi_rad = psi1;
        let (sin, cos) = psi1.sin_cos();
        let end_m = [c[0] + l * cos, c[1] + l * sin];
        let end_v = [cv[0] - l * psi_rate * sin, cv[1] + l * psi_rate * cos];
        let fw: [f64; 2] =
            std::array::from_fn(|j| k * (hand.position_m[j] - end_m[j]) - d * end_v[j]);
        let (st, ct) = cup.heading_rad.sin_cos();
        EndLoad {
            end_m,
            force_body_n: [ct * fw[0] + st * fw[1], -st * fw[0] + ct * fw[1]],
            tau_cup_nm: kc * (psi1 - cup.heading_rad),
        }
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> DampedEnd {
        DampedEnd {
            stiffness_n_per_m: 150.0,
            damping_ns_per_m: 30.0,
            lever_m: 0.6,
            cup_yaw_stiffness_n_per_rad: 1500.0,
        }
    }

    fn hand_at(p: [f64; 2]) -> HandReference {
        HandReference {
            position_m: p,
            velocity_m_per_s: [0.0; 2],
        }
    }

    #[test]
    fn turning_the_robot_under_a_still_bar_loads_the_cup_by_s_c_per_radian() {
        let m = model();
        // Bar along +x, hand on its end; the robot turned by +0.01 rad.
        let mut psi = 0.0;
        let cup = CupMotion {
            heading_rad: 0.01,
            ..CupMotion::default()
        };
        let load = m.step(&hand_at([0.6, 0.0]), &cup, &mut psi, 0.0);
        // τ = k_c (ψ − θ) = −2b·1500·0.01; per chamber τ/(2b) = −15 N.
        let per_chamber = load.tau_cup_nm / (2.0 * super::super::cup::CHAMBER_SPACING_M);
        assert!((per_chamber + 15.0).abs() < 1e-9, "{load:?}");
        // Property (iii): f moves along [−1, 1, 1, −1] for +Δθ.
        let f = super::super::cup::chamber_forces(0.0, load.tau_cup_nm, 0.0);
        assert!(
            f[0] < 0.0 && f[1] > 0.0 && f[2] > 0.0 && f[3] < 0.0,
            "{f:?}"
        );
    }

    #[test]
    fn the_bar_settles_where_moments_balance() {
        let m = model();
        // Hand 0.1 m to the left of the bar's end, robot fixed at θ = 0:
        // static balance K (h − c)·n L = k_c ψ (small angles):
        // ψ = K·0.1·L / (k_c + K L²)... with (h − c)·n = 0.1 cos ψ − 0.6 sin ψ.
        let mut psi = 0.0;
        let cup = CupMotion::default();
        for _ in 0..5000 {
            let _ = m.step(&hand_at([0.6, 0.1]), &cup, &mut psi, 0.002);
        }
        let kc = m.cup_yaw_stiffness_nm_per_rad();
        let residual = 150.0 * (0.1 * psi.cos() - 0.6 * psi.sin()) * 0.6 - kc * psi;
        assert!(residual.abs() < 1e-9, "ψ {psi}, residual {residual}");
        assert!(psi > 0.0 && psi < 0.1);
        // And the moment balance holds in the load: L (F·n) = τ.
        let load = m.step(&hand_at([0.6, 0.1]), &cup, &mut psi, 0.002);
        let n = [-psi.sin(), psi.cos()];
        let f_n = load.force_body_n[0] * n[0] + load.force_body_n[1] * n[1];
        assert!((0.6 * f_n - load.tau_cup_nm).abs() < 1e-6, "{load:?}");
    }

    #[test]
    fn the_person_damps_the_ends_absolute_velocity() {
        let m = model();
        // The cup slides +y at 0.2 m/s with the robot not turning and the
        // hand where the end is: the bar lags, the person resists −y.
        let mut psi = 0.0;
        let cup = CupMotion {
            velocity_m_per_s: [0.0, 0.2],
            ..CupMotion::default()
        };
        let load = m.step(&hand_at([0.6, 0.0]), &cup, &mut psi, 0.002);
        assert!(load.force_body_n[1] < 0.0, "{load:?}");
        assert!(psi < 0.0, "the end trails the cup: {psi}");
    }

    #[test]
    fn in_the_world_a_turned_robot_loads_the_cup_and_the_arc_needs_the_robot_to_follow() {
        use crate::sim::robot::RobotState;
        use crate::sim::{PersonMode, Scenario, ScenarioKind, SimWorld};
        let s = Scenario {
            person_model: super::super::PersonModel::DampedEnd,
            person_stiffness_n_per_m: 150.0,
            person_damping_ns_per_m: 30.0,
            sensor_hz: 500.0,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let mut w = SimWorld::new(s, PersonMode::Scripted).expect("valid");
        let rest = w.observe().true_f_n;
        w.set_robot(RobotState {
            pose_world: [0.0, 0.0, 0.01],
            velocity_body: [0.0; 3],
        });
        let turned = w.observe().true_f_n;
        // Before the bar moves: s_c = 1500 N/rad along d = [−1, 1, 1, −1]
        // (plus a few mN of pull: the cup point swung 3 mm with the body).
        for (i, d) in [-1.0, 1.0, 1.0, -1.0].into_iter().enumerate() {
            assert!((turned[i] - rest[i] - 15.0 * d).abs() < 0.01, "{turned:?}");
        }
        // A robot that stands still while the person walks the arc tears
        // the object off (the arm model's relaxed arm does too, later).
        let mut w = SimWorld::new(s, PersonMode::Scripted).expect("valid");
        let mut dropped = None;
        for _ in 0..6000 {
            let sample = w.step([0.0; 3], 0.002);
            if sample.detached {
                dropped = sample.detached_at_s;
                break;
            }
        }
        let t = dropped.expect("drops");
        assert!(
            t > s.start_delay_s && t < s.start_delay_s + s.move_time_s,
            "{t}"
        );
    }
}
