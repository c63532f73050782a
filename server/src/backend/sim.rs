//! The sim backend: the simulator's world stepped in real time by the
//! control thread, with the person either the operator (`POST
//! /api/sim/hand`) or a scripted scenario (`POST /api/sim/scenario`).
//!
//! TEMPORARY STAND-IN: until `tandem_core::sim::SimWorld` (the simulator
//! issue) lands, the "world" here maps the person's force straight to u_h
//! and to chamber forces with the cup's sign conventions (DESIGN §7 (i),
//! (ii)), and the robot follows the command exactly. No physics of its own
//! will stay here: this file switches to SimWorld when it is merged.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use rtrb::{Consumer, Producer, RingBuffer};
use serde::{Deserialize, Serialize};
use tandem_core::control::{LinkStatus, RobotCommand};
use tandem_core::mighty::CupGeometry;
use thiserror::Error;

use super::{Backend, BackendKind, EmergencyStop, SensorReading, TickTime};

/// The operator's hand: force and moment on the object's end, in {B}.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HandInput {
    /// Force along x of {B} (N).
    pub fx_n: f64,
    /// Force along y of {B} (N).
    pub fy_n: f64,
    /// Moment about z (N·m).
    pub tau_nm: f64,
}

/// A scripted person (the scenario file's keys, DESIGN §7).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// `translate` or `arc`.
    pub scenario: ScenarioKind,
    /// Translate: distance (m).
    pub distance_m: Option<f64>,
    /// Arc: angle (°).
    pub angle_deg: Option<f64>,
    /// Duration of the hand's minimum-jerk move (s).
    pub move_time_s: Option<f64>,
    /// Length of the run (s).
    pub duration_s: Option<f64>,
    /// Arm stiffness (N/m).
    pub person_stiffness_n_per_m: Option<f64>,
    /// Arm damping (N·s/m).
    pub person_damping_ns_per_m: Option<f64>,
    /// Lever from the cup to the hand (m).
    pub lever_m: Option<f64>,
    /// Robot velocity lag (s).
    pub robot_lag_s: Option<f64>,
    /// Sensor rate (Hz).
    pub sensor_hz: Option<f64>,
}

/// The scripted scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ScenarioKind {
    /// Straight move to a target, then hold.
    #[default]
    Translate,
    /// 90° arc around the robot.
    Arc,
}

/// A scenario value that breaks its rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("invalid scenario `{field}`: {rule}")]
pub struct ScenarioError {
    /// The key.
    pub field: &'static str,
    /// The rule.
    pub rule: &'static str,
}

impl ScenarioSpec {
    /// Every given value finite (and > 0 except the signed distance/angle).
    ///
    /// # Errors
    /// The first key that breaks its rule.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let signed = [
            ("distance_m", self.distance_m),
            ("angle_deg", self.angle_deg),
        ];
        for (field, v) in signed {
            if v.is_some_and(|v| !v.is_finite()) {
                return Err(ScenarioError {
                    field,
                    rule: "must be finite",
                });
            }
        }
        let positive = [
            ("move_time_s", self.move_time_s),
            ("duration_s", self.duration_s),
            ("person_stiffness_n_per_m", self.person_stiffness_n_per_m),
            ("person_damping_ns_per_m", self.person_damping_ns_per_m),
            ("lever_m", self.lever_m),
            ("robot_lag_s", self.robot_lag_s),
            ("sensor_hz", self.sensor_hz),
        ];
        for (field, v) in positive {
            if v.is_some_and(|v| !(v.is_finite() && v > 0.0)) {
                return Err(ScenarioError {
                    field,
                    rule: "must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// What the API sends the sim (through a lock-free ring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimCommand {
    /// The operator's hand (the person becomes the operator).
    Hand(HandInput),
    /// Start a scripted person now.
    Scenario(ScenarioSpec),
}

/// The API's end of the sim: pushes commands; a full ring refuses.
#[derive(Debug)]
pub struct SimHandle {
    tx: Mutex<Producer<SimCommand>>,
}

impl SimHandle {
    /// Queues a command for the next tick; false if the ring is full.
    pub fn send(&self, command: SimCommand) -> bool {
        match self.tx.lock() {
            Ok(mut tx) => tx.push(command).is_ok(),
            Err(_) => false,
        }
    }
}

/// Sim settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// The hand falls back to zero when not refreshed for this long (s).
    pub hand_timeout_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            hand_timeout_s: 0.2,
        }
    }
}

#[derive(Debug, Default)]
struct ZeroFlag(AtomicBool);

impl EmergencyStop for ZeroFlag {
    fn command_zero(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
}

#[derive(Debug, Clone, Copy)]
enum Person {
    Operator { hand: HandInput, updated_s: f64 },
    Scripted { spec: ScenarioSpec, started_s: f64 },
}

/// The sim backend (stand-in world, see the module docs).
#[derive(Debug)]
pub struct SimBackend {
    rx: Consumer<SimCommand>,
    config: SimConfig,
    person: Person,
    command: RobotCommand,
    robot_pose: [f64; 3],
    detached: bool,
    f_min_n: f64,
    b_m: f64,
    zero: Arc<ZeroFlag>,
}

/// Room for this many sim commands between two ticks.
const SIM_RING: usize = 256;

impl SimBackend {
    /// The backend and the API's handle to it.
    #[must_use]
    pub fn new(config: SimConfig) -> (Self, SimHandle) {
        let (tx, rx) = RingBuffer::new(SIM_RING);
        let backend = Self {
            rx,
            config,
            person: Person::Operator {
                hand: HandInput::default(),
                updated_s: f64::NEG_INFINITY,
            },
            command: RobotCommand::STOP,
            robot_pose: [0.0; 3],
            detached: false,
            f_min_n: tandem_core::params::Params::default().f_min,
            b_m: CupGeometry::default().b_m,
            zero: Arc::default(),
        };
        (backend, SimHandle { tx: Mutex::new(tx) })
    }

    /// The person's wrench on the object end at `t_s` (stand-in).
    fn person_wrench(&self, t_s: f64) -> HandInput {
        match self.person {
            Person::Operator { hand, updated_s } => {
                if t_s - updated_s <= self.config.hand_timeout_s {
                    hand
                } else {
                    HandInput::default()
                }
            }
            Person::Scripted { spec, started_s } => {
                let move_s = spec.move_time_s.unwrap_or(3.0);
                if t_s - started_s > move_s {
                    return HandInput::default();
                }
                match spec.scenario {
                    ScenarioKind::Translate => HandInput {
                        fx_n: 10.0 * spec.distance_m.unwrap_or(1.0).signum(),
                        ..HandInput::default()
                    },
                    ScenarioKind::Arc => HandInput {
                        fy_n: 5.0,
                        tau_nm: 0.5 * spec.angle_deg.unwrap_or(90.0).signum(),
                        ..HandInput::default()
                    },
                }
            }
        }
    }
}

impl Backend for SimBackend {
    fn kind(&self) -> BackendKind {
        BackendKind::Sim
    }

    fn read(&mut self, time: &TickTime) -> SensorReading {
        while let Ok(cmd) = self.rx.pop() {
            self.person = match cmd {
                SimCommand::Hand(hand) => Person::Operator {
                    hand,
                    updated_s: time.t_s,
                },
                SimCommand::Scenario(spec) => Person::Scripted {
                    spec,
                    started_s: time.t_s,
                },
            };
        }
        if self.zero.0.load(Ordering::Relaxed) {
            self.command = RobotCommand::STOP;
        }
        // The robot follows the last command exactly (stand-in).
        let [vx, vy, wz] = self.command.velocity_body;
        let (sin, cos) = self.robot_pose[2].sin_cos();
        self.robot_pose[0] += (cos * vx - sin * vy) * time.dt_s;
        self.robot_pose[1] += (sin * vx + cos * vy) * time.dt_s;
        self.robot_pose[2] += wz * time.dt_s;
        let hand = self.person_wrench(time.t_s);
        let (u_h, f) = if self.detached {
            ([0.0; 3], [0.0; 4])
        } else {
            // DESIGN §7: a pull away puts every chamber in tension; a yaw
            // moment τ adds +τ/(2b) to P1, P4 and −τ/(2b) to P2, P3.
            let pull = -hand.fx_n / 4.0;
            let twist = hand.tau_nm / (2.0 * self.b_m);
            (
                [hand.fx_n, hand.fy_n, hand.tau_nm],
                [pull + twist, pull - twist, pull - twist, pull + twist],
            )
        };
        if f.iter().copied().fold(f64::INFINITY, f64::min) < self.f_min_n {
            self.detached = true;
        }
        SensorReading {
            u_h,
            f,
            fresh: true,
            detached: self.detached,
            robot_pose: self.robot_pose,
            sensor_link: LinkStatus::Ok,
            robot_link: LinkStatus::Ok,
        }
    }

    fn command(&mut self, command: &RobotCommand) {
        self.command = if self.zero.0.load(Ordering::Relaxed) {
            RobotCommand::STOP
        } else {
            *command
        };
    }

    fn reset(&mut self) {
        self.robot_pose = [0.0; 3];
        self.detached = false;
        self.command = RobotCommand::STOP;
        self.person = Person::Operator {
            hand: HandInput::default(),
            updated_s: f64::NEG_INFINITY,
        };
    }

    fn emergency_stop(&self) -> Arc<dyn EmergencyStop> {
        self.zero.clone()
    }
}
