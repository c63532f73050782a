//! The person (DESIGN §7): an arm impedance that pulls the object's end
//! toward a minimum-jerk hand reference (the scripted experiments), or a
//! hand force set by an operator (the live server).

use serde::{Deserialize, Serialize};

use super::scenario::{Scenario, ScenarioKind};

/// Who moves the object's far end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PersonMode {
    /// The scenario's scripted person (translate or arc).
    #[default]
    Scripted,
    /// An operator's [`HandInput`] (none set: the person lets the object rest).
    External,
}

/// How the scripted person and the object load the cup.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PersonModel {
    /// DESIGN §7: the object on the robot's x axis, an arm impedance on the
    /// error to the hand reference ([`arm_force`]).
    #[default]
    Arm,
    /// The second model: the person damps the object end's absolute
    /// velocity, the bar turns on a cup stiff in yaw
    /// ([`super::damped_end`]).
    DampedEnd,
}

/// A force set by an operator, in {B}, applied at the object's far end.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandInput {
    /// Force along body x (N); positive pulls the object away from the robot.
    pub fx_n: f64,
    /// Force along body y (N); positive pulls it to the robot's left.
    pub fy_n: f64,
    /// Yaw moment (N·m) of the hand about the vertical.
    pub tau_nm: f64,
}

impl HandInput {
    /// All three values finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.fx_n.is_finite() && self.fy_n.is_finite() && self.tau_nm.is_finite()
    }
}

/// The minimum-jerk profile σ(s) = 10s³ − 15s⁴ + 6s⁵ on s ∈ [0, 1] (clamped
/// outside) and its derivative dσ/ds.
#[must_use]
pub fn min_jerk(s: f64) -> (f64, f64) {
    let s = s.clamp(0.0, 1.0);
    let s2 = s * s;
    let sigma = s2 * s * (10.0 + s * (-15.0 + 6.0 * s));
    let dsigma = 30.0 * s2 * (1.0 - s) * (1.0 - s);
    (sigma, dsigma)
}

/// Where the person wants their hand, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HandReference {
    /// Position (m).
    pub position_m: [f64; 2],
    /// Velocity (m/s).
    pub velocity_m_per_s: [f64; 2],
}

/// The scripted hand reference at `t_s`. Both scripts start with the hand
/// on the object's end with the robot at the origin facing +x, wait
/// `start_delay_s`, move for `move_time_s` along a minimum-jerk profile,
/// then hold: `translate` straight along +x by `distance_m`; `arc` around
/// the robot's start position at the end's radius, by `angle_deg`.
#[must_use]
pub fn hand_reference(scenario: &Scenario, t_s: f64) -> HandReference {
    let r = scenario.end_radius_m();
    let s = (t_s - scenario.start_delay_s) / scenario.move_time_s;
    let (sigma, dsigma) = min_jerk(s);
    let rate = dsigma / scenario.move_time_s; // dσ/dt
    match scenario.kind {
        ScenarioKind::Translate => {
            let d = scenario.distance_m;
            HandReference {
                position_m: [r + d * sigma, 0.0],
                velocity_m_per_s: [d * rate, 0.0],
            }
        }
        ScenarioKind::Arc => {
            let total = scenario.angle_deg.to_radians();
            let (sin, cos) = (total * sigma).sin_cos();
            let omega = total * rate;
            HandReference {
                position_m: [r * cos, r * sin],
                velocity_m_per_s: [-r * sin * omega, r * cos * omega],
            }
        }
    }
}

/// The arm's force (N, world frame) on the object's end: a spring K and a
/// damper D toward the hand reference, F = K (h − e) + D (ḣ − ė).
#[must_use]
pub fn arm_force(
    scenario: &Scenario,
    hand: &HandReference,
    end_position_m: [f64; 2],
    end_velocity_m_per_s: [f64; 2],
) -> [f64; 2] {
    let k = scenario.person_stiffness_n_per_m;
    let d = scenario.person_damping_ns_per_m;
    std::array::from_fn(|j| {
        k * (hand.position_m[j] - end_position_m[j])
            + d * (hand.velocity_m_per_s[j] - end_velocity_m_per_s[j])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_jerk_by_hand() {
        assert_eq!(min_jerk(0.0), (0.0, 0.0));
        assert_eq!(min_jerk(1.0), (1.0, 0.0));
        let (mid, dmid) = min_jerk(0.5);
        assert!((mid - 0.5).abs() < 1e-15);
        assert!((dmid - 1.875).abs() < 1e-15, "peak speed is 15/8 the mean");
        assert_eq!(min_jerk(-3.0), (0.0, 0.0));
        assert_eq!(min_jerk(7.0), (1.0, 0.0));
        // The derivative matches a finite difference.
        for s in [0.1, 0.3, 0.77] {
            let h = 1e-6;
            let fd = (min_jerk(s + h).0 - min_jerk(s - h).0) / (2.0 * h);
            assert!((fd - min_jerk(s).1).abs() < 1e-8);
        }
    }

    #[test]
    fn translate_reference_starts_on_the_end_and_stops_at_the_target() {
        let s = Scenario::new(ScenarioKind::Translate);
        let r = s.end_radius_m();
        let start = hand_reference(&s, 0.0);
        assert_eq!(start.position_m, [r, 0.0]);
        let end = hand_reference(&s, s.start_delay_s + s.move_time_s + 1.0);
        assert!((end.position_m[0] - (r + s.distance_m)).abs() < 1e-12);
        assert_eq!(end.velocity_m_per_s, [0.0, 0.0]);
        let mid = hand_reference(&s, s.start_delay_s + 0.5 * s.move_time_s);
        let peak = 1.875 * s.distance_m / s.move_time_s;
        assert!((mid.velocity_m_per_s[0] - peak).abs() < 1e-12);
    }

    #[test]
    fn arc_reference_keeps_its_radius_and_ends_at_the_angle() {
        let s = Scenario::new(ScenarioKind::Arc);
        let r = s.end_radius_m();
        for k in 0..100 {
            let t = 0.1 * f64::from(k);
            let h = hand_reference(&s, t);
            let radius = h.position_m[0].hypot(h.position_m[1]);
            assert!((radius - r).abs() < 1e-12);
            // Tangential: the velocity is orthogonal to the radius.
            let dot =
                h.position_m[0] * h.velocity_m_per_s[0] + h.position_m[1] * h.velocity_m_per_s[1];
            assert!(dot.abs() < 1e-12);
        }
        let end = hand_reference(&s, 100.0);
        assert!(end.position_m[0].abs() < 1e-12 && (end.position_m[1] - r).abs() < 1e-12);
    }

    #[test]
    fn arm_is_a_spring_and_a_damper() {
        let s = Scenario::default();
        let hand = HandReference {
            position_m: [1.0, 0.0],
            velocity_m_per_s: [0.0, 0.5],
        };
        let f = arm_force(&s, &hand, [0.9, 0.0], [0.0, 0.0]);
        let k = s.person_stiffness_n_per_m;
        let d = s.person_damping_ns_per_m;
        assert!((f[0] - 0.1 * k).abs() < 1e-12);
        assert!((f[1] - 0.5 * d).abs() < 1e-12);
    }

    #[test]
    fn hand_input_json_names() {
        let h: HandInput = serde_json::from_str(r#"{"fx_n": 3, "tau_nm": -1}"#).expect("valid");
        assert_eq!(
            h,
            HandInput {
                fx_n: 3.0,
                fy_n: 0.0,
                tau_nm: -1.0
            }
        );
        assert!(serde_json::from_str::<HandInput>(r#"{"fz_n": 3}"#).is_err());
        assert!(
            !HandInput {
                fx_n: f64::NAN,
                ..h
            }
            .is_finite()
        );
    }
}
