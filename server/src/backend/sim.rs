//! The sim backend: [`SimWorld`] (DESIGN §7) stepped in real time by the
//! control thread, with the person either the operator (`POST
//! /api/sim/hand`) or a scripted scenario (`POST /api/sim/scenario`).
//!
//! Per tick, `read` applies queued sim commands, lets an operator's hand go
//! once it has not been refreshed for the hand timeout, and steps the world
//! by the tick's dt under the previous tick's command; `command` stores the
//! command for the next step. All of it allocation-free (the world's own
//! test proves its step is).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use rtrb::{Consumer, Producer, RingBuffer};
use tandem_core::control::{LinkStatus, RobotCommand};
use tandem_core::plausibility::{PlausibilityGate, Verdict};
use tandem_core::sim::{HandInput, PersonMode, Scenario, SimWorld};
use tandem_core::trial_closed_loop::SimStart;

use super::{Backend, BackendKind, EmergencyStop, SensorReading, TickTime};
use crate::config::SimConfig;

/// What the API sends the sim (through a lock-free ring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SimCommand {
    /// The operator's hand (the person becomes the operator).
    Hand(HandInput),
    /// A scripted person from now on: the world restarts with this
    /// (validated) scenario, robot at the origin, script at t = 0.
    Scenario(Scenario),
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

#[derive(Debug, Default)]
struct ZeroFlag(AtomicBool);

impl EmergencyStop for ZeroFlag {
    fn command_zero(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
}

/// The sim backend.
#[derive(Debug)]
pub struct SimBackend {
    rx: Consumer<SimCommand>,
    world: SimWorld,
    hand_timeout_s: f64,
    /// Grid time (s) of the last hand input, while one is held.
    hand_since_s: Option<f64>,
    command: RobotCommand,
    zero: Arc<ZeroFlag>,
    /// The plausibility gate, forces only (DESIGN §8): the simulated cup
    /// has no pressures and no serial line to corrupt, and the arc
    /// scenario's yaw ramps would trip the jump limits (docs/hardware.md).
    gate: PlausibilityGate,
    /// Its verdict on the held sample.
    verdict: Verdict,
    /// The world at each start, out to the recorder (when one listens).
    starts: Option<Producer<SimStart>>,
}

/// Room for this many sim commands between two ticks.
const SIM_RING: usize = 256;

impl SimBackend {
    /// The backend and the API's handle to it, with the operator holding
    /// the object (no force until `POST /api/sim/hand`).
    ///
    /// # Errors
    /// The configured scenario breaks a rule.
    pub fn new(config: SimConfig) -> Result<(Self, SimHandle), tandem_core::sim::ScenarioError> {
        let (tx, rx) = RingBuffer::new(SIM_RING);
        let backend = Self {
            rx,
            world: SimWorld::new(config.scenario, PersonMode::External)?,
            hand_timeout_s: config.hand_timeout_s,
            hand_since_s: None,
            command: RobotCommand::STOP,
            zero: Arc::default(),
            gate: PlausibilityGate::default(),
            verdict: Verdict::Accepted,
            starts: None,
        };
        Ok((backend, SimHandle { tx: Mutex::new(tx) }))
    }

    /// The recorder's end of the world-at-start ring (a few starts fit
    /// between two recorder passes).
    pub fn record_starts(&mut self) -> Consumer<SimStart> {
        let (tx, rx) = RingBuffer::new(8);
        self.starts = Some(tx);
        rx
    }

    fn apply(&mut self, command: SimCommand, t_s: f64) {
        match command {
            SimCommand::Hand(hand) => {
                self.world.set_person(PersonMode::External);
                self.world.set_hand_input(Some(hand));
                self.hand_since_s = Some(t_s);
            }
            SimCommand::Scenario(scenario) => {
                // Validated by the API; a refused one leaves the world as is.
                if let Ok(world) = SimWorld::new(scenario, PersonMode::Scripted) {
                    self.world = world;
                    self.hand_since_s = None;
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
            self.apply(cmd, time.t_s);
        }
        if self
            .hand_since_s
            .is_some_and(|since| time.t_s - since > self.hand_timeout_s)
        {
            // The operator let go (or their client died).
            self.world.set_hand_input(None);
            self.hand_since_s = None;
        }
        if self.zero.0.load(Ordering::Relaxed) {
            self.command = RobotCommand::STOP;
        }
        let sample = self.world.step(self.command.velocity_body, time.dt_s);
        if sample.new_sample {
            self.verdict = self.gate.check_forces(&sample.f_n, &sample.u_h);
        }
        SensorReading {
            u_h: sample.u_h,
            f: sample.f_n,
            fresh: sample.new_sample,
            detached: sample.detached,
            robot_pose: sample.robot_pose,
            sensor_link: LinkStatus::Ok,
            robot_link: LinkStatus::Ok,
            sensor_verdict: self.verdict,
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
        self.world.reset();
        self.world.set_hand_input(None);
        self.hand_since_s = None;
        self.command = RobotCommand::STOP;
    }

    fn emergency_stop(&self) -> Arc<dyn EmergencyStop> {
        self.zero.clone()
    }

    fn started(&mut self, seq: u64, t_s: f64) {
        // What `read` would apply first this tick (a scenario set just
        // before the start): the copy must be the world the tick steps.
        while let Ok(cmd) = self.rx.pop() {
            self.apply(cmd, t_s);
        }
        if let Some(tx) = &mut self.starts {
            // SimWorld is plain data: the copy does not allocate.
            let _ = tx.push(SimStart {
                seq,
                world: self.world.clone(),
                command: self.command,
                verdict: self.verdict,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tick(b: &mut SimBackend, k: u32) -> SensorReading {
        b.read(&TickTime {
            t_s: f64::from(k) * 0.002,
            dt_s: 0.002,
            now_ns: 0,
        })
    }

    #[test]
    fn the_hand_pulls_then_lets_go_after_the_timeout() {
        let (mut b, handle) = SimBackend::new(SimConfig::default()).expect("valid");
        assert!(handle.send(SimCommand::Hand(HandInput {
            fx_n: 20.0,
            ..HandInput::default()
        })));
        let mut pulled = false;
        for k in 0..100 {
            let r = tick(&mut b, k);
            pulled |= r.u_h[0] > 5.0;
        }
        assert!(
            pulled,
            "a pull away shows as +f_x within 0.2 s (10 Hz sensor)"
        );
        assert!(b.world.hand_input().is_some());
        for k in 100..400 {
            tick(&mut b, k);
        }
        assert_eq!(b.world.hand_input(), None, "let go after 200 ms");
    }

    #[test]
    fn a_scenario_restarts_the_world_scripted_and_reset_keeps_it() {
        let (mut b, handle) = SimBackend::new(SimConfig::default()).expect("valid");
        b.command(&RobotCommand {
            velocity_body: [0.5, 0.0, 0.0],
            drive: tandem_core::control::DriveMode::Walk,
        });
        for k in 0..500 {
            tick(&mut b, k);
        }
        assert!(b.world.observe().robot_pose[0] > 0.1);
        assert!(handle.send(SimCommand::Scenario(Scenario::new(
            tandem_core::sim::ScenarioKind::Arc
        ))));
        b.command(&RobotCommand::STOP);
        let r = tick(&mut b, 500);
        assert_eq!(b.world.person(), PersonMode::Scripted);
        assert!(r.robot_pose[0].abs() < 1e-9, "restarted at the origin");
        b.emergency_stop().command_zero();
        b.command(&RobotCommand {
            velocity_body: [0.5, 0.0, 0.0],
            drive: tandem_core::control::DriveMode::Walk,
        });
        assert_eq!(b.command, RobotCommand::STOP, "the panic flag forces zero");
    }

    /// The world handed over at a start is the one the start's tick steps:
    /// a scenario set just before the start, in the same tick, is in it
    /// (CI found a copy taken before it was applied).
    #[test]
    fn the_world_at_a_start_includes_a_scenario_set_in_the_same_tick() {
        let (mut b, handle) = SimBackend::new(SimConfig::default()).expect("valid");
        let mut starts = b.record_starts();
        for k in 0..10 {
            tick(&mut b, k);
        }
        assert!(handle.send(SimCommand::Scenario(Scenario::new(
            tandem_core::sim::ScenarioKind::Arc
        ))));
        b.started(10, 0.02);
        let start = starts.pop().expect("a copy");
        assert_eq!(start.seq, 10);
        assert_eq!(start.world.person(), PersonMode::Scripted);
        // And the tick then steps that same world.
        let mut world = start.world.clone();
        let expected = world.step(start.command.velocity_body, 0.002);
        let r = tick(&mut b, 10);
        assert_eq!((r.u_h, r.f), (expected.u_h, expected.f_n));
    }
}
