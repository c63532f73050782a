//! [`SimWorld`]: the robot, the object on the cup, the person and the
//! sensor, stepped together. One `step` per control tick; allocation-free,
//! so a real-time thread can drive it, and serialisable, so a run can be
//! saved and resumed bit for bit.

use serde::{Deserialize, Serialize};

use super::cup::{Sensor, chamber_forces, lets_go, load_at_cup};
use super::damped_end::{CupMotion, DampedEnd};
use super::person::{HandInput, PersonMode, PersonModel, arm_force, hand_reference};
use super::robot::{RobotModel, RobotState};
use super::scenario::{Scenario, ScenarioError};
use super::sensor_channel::SensorChannel;
use crate::logs::format::add_time_s;
use crate::mighty::WrenchMap;

/// What the world shows after a step: what the controller may use (the
/// held sensor sample) and the ground truth (for plots, metrics and tests).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SimSample {
    /// World time (s) of this sample.
    pub time_s: f64,
    /// The held sensor sample f_1..f_4 (N, compression positive): the
    /// controller's input.
    pub f_n: [f64; 4],
    /// u_h = WrenchMap(f) = [f_x (N), f_y (N), τ_z (N·m)] of the held sample.
    pub u_h: [f64; 3],
    /// A new sensor sample arrived at this step.
    pub new_sample: bool,
    /// World time (s) at which the held sample arrived (its delivery, after
    /// the channel's latency): the sample's age is `time_s` − this.
    #[serde(default)]
    pub sample_at_s: f64,
    /// The true chamber forces now (N); 0 once detached.
    pub true_f_n: [f64; 4],
    /// Robot pose [x (m), y (m), θ (rad)], world frame.
    pub robot_pose: [f64; 3],
    /// Robot body velocity [v_x (m/s), v_y (m/s), ω (rad/s)] in {B}.
    pub robot_velocity: [f64; 3],
    /// The person's hand (m, world): the scripted reference, or the object's
    /// end under an operator's force.
    pub hand_m: [f64; 2],
    /// The object's far end (m, world); it stays in the hand once detached.
    pub object_end_m: [f64; 2],
    /// The person's force on the object's end (N, {B}); 0 once detached.
    pub person_force_body_n: [f64; 2],
    /// The yaw moment (N·m) the person applies about the cup (lever · F_y
    /// plus the hand's own moment); 0 once detached.
    pub person_tau_cup_nm: f64,
    /// The object has dropped (latched until `reset`).
    pub detached: bool,
    /// When it dropped (s); `None` while held.
    pub detached_at_s: Option<f64>,
}

impl SimSample {
    /// Age (s) of the held sample: the time since it arrived (0 at the
    /// step that brought it, then growing until the next one).
    #[must_use]
    pub fn sample_age_s(&self) -> f64 {
        (self.time_s - self.sample_at_s).max(0.0)
    }
}

/// A world's script starts with its clock (the serde default, so a world
/// saved before scripts could be held loads unchanged).
#[allow(clippy::unnecessary_wraps)] // serde's default wants this type
fn script_from_zero() -> Option<f64> {
    Some(0.0)
}

/// The whole simulated world. Serialises without the wrench map, which is
/// a constant rebuilt on load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimWorld {
    scenario: Scenario,
    model: RobotModel,
    person: PersonMode,
    hand_input: Option<HandInput>,
    robot: RobotState,
    sensor: Sensor,
    last: SimSample,
    /// World time (s) at which the scripted person's script began, or
    /// `None` while it is held at its first pose (a server holds it after
    /// a reset until the next start, so a person never walks off while the
    /// controller is idle). A fresh world starts its script at t = 0.
    #[serde(default = "script_from_zero")]
    script_origin_s: Option<f64>,
    /// ψ (rad, world): the bar's angle in the `damped_end` person model
    ///; unused by the default `arm` model.
    #[serde(default)]
    object_angle_rad: f64,
    /// Noise and latency between the sensor and the controller;
    /// bypassed when both are 0.
    #[serde(default)]
    channel: SensorChannel,
    #[serde(skip)]
    wrench_map: WrenchMap,
}

impl SimWorld {
    /// A world at t = 0 for `scenario` (validated), with the robot at the
    /// origin facing +x, the object resting on the cup and the hand on its
    /// end. The sensor takes its first sample at t = 0.
    ///
    /// # Errors
    /// The first scenario value that breaks its rule.
    pub fn new(scenario: Scenario, person: PersonMode) -> Result<Self, ScenarioError> {
        scenario.validate()?;
        let mut world = Self {
            scenario,
            model: RobotModel::from_scenario(&scenario),
            person,
            hand_input: None,
            robot: RobotState::default(),
            sensor: Sensor::new(scenario.sensor_hz, scenario.sensor_dead_zone_n),
            last: SimSample::default(),
            script_origin_s: script_from_zero(),
            object_angle_rad: 0.0,
            channel: SensorChannel::new(scenario.sensor_noise_n, scenario.sensor_latency_s),
            wrench_map: WrenchMap::default(),
        };
        world.reset();
        Ok(world)
    }

    /// Back to t = 0: robot at the origin and at rest, object attached,
    /// sensor restarted, the script's clock from zero. The person mode and
    /// the operator's input are kept.
    pub fn reset(&mut self) {
        self.robot = RobotState::default();
        self.script_origin_s = script_from_zero();
        self.sensor = Sensor::new(self.scenario.sensor_hz, self.scenario.sensor_dead_zone_n);
        self.last = SimSample::default();
        self.object_angle_rad = self.robot.pose_world[2];
        self.channel =
            SensorChannel::new(self.scenario.sensor_noise_n, self.scenario.sensor_latency_s);
        self.settle(0.0, true);
    }

    /// Holds the scripted person at the script's first pose until
    /// [`start_script`](Self::start_script).
    pub fn hold_script(&mut self) {
        self.script_origin_s = None;
    }

    /// Starts a held script now (world time); a running one goes on.
    pub fn start_script(&mut self) {
        if self.script_origin_s.is_none() {
            self.script_origin_s = Some(self.last.time_s);
        }
    }

    /// Time into the script (s): `None` while it is held.
    #[must_use]
    pub fn script_time_s(&self) -> Option<f64> {
        self.script_origin_s.map(|o| self.last.time_s - o)
    }

    /// The scenario in force.
    #[must_use]
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Who moves the object's end.
    #[must_use]
    pub fn person(&self) -> PersonMode {
        self.person
    }

    /// Switches between the scripted person and an operator (takes effect
    /// at the next step).
    pub fn set_person(&mut self, person: PersonMode) {
        self.person = person;
    }

    /// Sets (`Some`) or clears (`None`) the operator's hand force; used in
    /// [`PersonMode::External`]. A non-finite input is ignored (cleared).
    pub fn set_hand_input(&mut self, input: Option<HandInput>) {
        self.hand_input = input.filter(HandInput::is_finite);
    }

    /// The operator's hand force in force, if any.
    #[must_use]
    pub fn hand_input(&self) -> Option<HandInput> {
        self.hand_input
    }

    /// The robot's physical state.
    #[must_use]
    pub fn robot(&self) -> &RobotState {
        &self.robot
    }

    /// Places the robot (tests, a server's "move robot"); the forces and
    /// the detachment check follow at the current time, and the sensor
    /// reads the new forces at once (off its grid, which it keeps).
    pub fn set_robot(&mut self, robot: RobotState) {
        self.robot = robot;
        self.settle(self.last.time_s, false);
        self.sensor.force_sample(&self.last.true_f_n);
        self.last.f_n = self.sensor.held_n;
        self.last.u_h = self.wrench_map.apply(&self.last.f_n);
        self.last.new_sample = true;
        self.last.sample_at_s = self.last.time_s;
    }

    /// The latest sample without stepping.
    #[must_use]
    pub fn observe(&self) -> SimSample {
        self.last
    }

    /// Advances the world by `dt_s` with the robot walking on `command_v`
    /// ([v_x, v_y, ω] in {B}); returns the sample at the end of the step.
    /// A `dt_s` that is not finite and > 0 moves nothing.
    pub fn step(&mut self, command_v: [f64; 3], dt_s: f64) -> SimSample {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            self.last.new_sample = false;
            return self.last;
        }
        self.robot.step(&self.model, command_v, dt_s);
        // On the nanosecond grid when both are whole nanoseconds, so a
        // long run's times (and `detached_at_s`) print exactly.
        let t_s = add_time_s(self.last.time_s, dt_s);
        self.settle(t_s, true);
        self.last
    }

    /// Recomputes the person's force, the chamber forces and the detachment
    /// at `t_s` for the current robot state, and lets the sensor sample.
    fn settle(&mut self, t_s: f64, sample: bool) {
        let s = &self.scenario;
        let end_x = s.end_radius_m();
        let (end_m, end_v) = self.robot.point_on_x_axis(end_x);
        let (sin, cos) = self.robot.pose_world[2].sin_cos();
        let dt_s = t_s - self.last.time_s;
        // The bar's own moment on the cup, in the `damped_end` model only.
        let (mut tau_cup, mut end_override) = (None, None);
        let (hand_m, force_body, tau_hand) = match self.person {
            PersonMode::Scripted if s.person_model == PersonModel::DampedEnd => {
                let hand = hand_reference(s, self.script_origin_s.map_or(0.0, |o| t_s - o));
                let (cup_m, cup_v) = self.robot.point_on_x_axis(s.cup_offset_m);
                let model = DampedEnd {
                    stiffness_n_per_m: s.person_stiffness_n_per_m,
                    damping_ns_per_m: s.person_damping_ns_per_m,
                    lever_m: s.lever_m,
                    cup_yaw_stiffness_n_per_rad: s.cup_yaw_stiffness_n_per_rad,
                };
                let cup = CupMotion {
                    position_m: cup_m,
                    velocity_m_per_s: cup_v,
                    heading_rad: self.robot.pose_world[2],
                };
                let step_s = if self.last.detached { 0.0 } else { dt_s };
                let load = model.step(&hand, &cup, &mut self.object_angle_rad, step_s);
                tau_cup = Some(load.tau_cup_nm);
                end_override = Some(load.end_m);
                (hand.position_m, load.force_body_n, 0.0)
            }
            PersonMode::Scripted => {
                // Held: the script's first pose (t = 0 of the script).
                let hand = hand_reference(s, self.script_origin_s.map_or(0.0, |o| t_s - o));
                let fw = arm_force(s, &hand, end_m, end_v);
                // World to body: Rᵀ(θ).
                let fb = [cos * fw[0] + sin * fw[1], -sin * fw[0] + cos * fw[1]];
                (hand.position_m, fb, 0.0)
            }
            PersonMode::External => {
                let h = self.hand_input.unwrap_or_default();
                (end_m, [h.fx_n, h.fy_n], h.tau_nm)
            }
        };
        let was_detached = self.last.detached;
        let mut next = SimSample {
            time_s: t_s,
            robot_pose: self.robot.pose_world,
            robot_velocity: self.robot.velocity_body,
            hand_m,
            object_end_m: hand_m,
            detached: was_detached,
            detached_at_s: self.last.detached_at_s,
            ..SimSample::default()
        };
        if !was_detached {
            let (fx, tau) = load_at_cup(force_body, tau_hand, s.lever_m);
            let tau = tau_cup.unwrap_or(tau);
            let f = chamber_forces(fx, tau, s.cup_pitch_moment_nm);
            next.true_f_n = f;
            next.object_end_m = end_override.unwrap_or(end_m);
            next.person_force_body_n = force_body;
            next.person_tau_cup_nm = tau;
            // The tick that breaks the seal still shows the breaking forces;
            // from the next one on the cup is unloaded.
            if lets_go(&f, s.detach_force_n) {
                next.detached = true;
                next.detached_at_s = Some(t_s);
            }
        }
        next.new_sample = sample && self.sensor.update(t_s, &next.true_f_n);
        next.f_n = self.sensor.held_n;
        if !self.channel.is_transparent() {
            if next.new_sample {
                self.channel.push(t_s, &self.sensor.held_n);
            }
            next.new_sample = self.channel.deliver(t_s);
            next.f_n = self.channel.held_n;
        }
        next.u_h = self.wrench_map.apply(&next.f_n);
        next.sample_at_s = if next.new_sample {
            t_s
        } else {
            self.last.sample_at_s
        };
        self.last = next;
    }
}

#[cfg(test)]
#[path = "world_tests.rs"]
mod tests;
