//! The sim backend: [`SimWorld`] (DESIGN §7) stepped in real time by the
//! control thread, with the person either the operator (`POST
//! /api/sim/hand`) or a scripted scenario (`POST /api/sim/scenario`).
//!
//! Per tick, `read` applies queued sim commands, lets an operator's hand go
//! once it has not been refreshed for the hand timeout, and steps the world
//! by the tick's dt under the previous tick's command; `command` stores the
//! command for the next step. All of it allocation-free (the world's own
//! test proves its step is).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use rtrb::{Consumer, Producer, RingBuffer};
use tandem_core::control::{LinkStatus, RobotCommand};
use tandem_core::mighty::plausibility::{PlausibilityGate, Verdict};
use tandem_core::protocol::state::{SimPerson, SimReport};
use tandem_core::sim::{HandInput, PersonMode, Scenario, SimWorld};
use tandem_core::trial::closed_loop::SimStart;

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
    /// The scenario last set (API side only; the loop never locks it).
    scenario: Mutex<Scenario>,
    /// What the loop publishes of the person each tick.
    person: Arc<PersonStatus>,
}

impl SimHandle {
    /// Queues a command for the next tick; false if the ring is full.
    pub fn send(&self, command: SimCommand) -> bool {
        let sent = match self.tx.lock() {
            Ok(mut tx) => tx.push(command).is_ok(),
            Err(_) => false,
        };
        if let (true, SimCommand::Scenario(scenario)) = (sent, command)
            && let Ok(mut s) = self.scenario.lock()
        {
            *s = scenario;
        }
        sent
    }

    /// The person now, for `GET /api/state`.
    pub fn report(&self) -> SimReport {
        let s = self.scenario.lock().map(|s| *s).unwrap_or_default();
        let p = &self.person;
        let scripted = p.scripted.load(Ordering::Relaxed);
        let script_s = f64::from_bits(p.script_s_bits.load(Ordering::Relaxed));
        SimReport {
            person: if scripted {
                SimPerson::Scripted
            } else {
                SimPerson::Operator
            },
            scenario: s.kind,
            distance_m: s.distance_m,
            angle_deg: s.angle_deg,
            start_delay_s: s.start_delay_s,
            move_time_s: s.move_time_s,
            script_s: (scripted && script_s.is_finite()).then_some(script_s),
            hand_held: p.hand_held.load(Ordering::Relaxed),
        }
    }
}

/// The person as the loop last stepped it: plain atomics, written with
/// relaxed stores each tick (no lock in the control thread).
#[derive(Debug)]
struct PersonStatus {
    scripted: AtomicBool,
    /// Time into the script (s) as f64 bits; NaN while held.
    script_s_bits: AtomicU64,
    hand_held: AtomicBool,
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
    /// The person, published for the API.
    person: Arc<PersonStatus>,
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
        let person = Arc::new(PersonStatus {
            scripted: AtomicBool::new(false),
            script_s_bits: AtomicU64::new(f64::NAN.to_bits()),
            hand_held: AtomicBool::new(false),
        });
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
            person: person.clone(),
        };
        let handle = SimHandle {
            tx: Mutex::new(tx),
            scenario: Mutex::new(config.scenario),
            person,
        };
        Ok((backend, handle))
    }

    /// The recorder's end of the world-at-start ring (a few starts fit
    /// between two recorder passes).
    pub fn record_starts(&mut self) -> Consumer<SimStart> {
        let (tx, rx) = RingBuffer::new(8);
        self.starts = Some(tx);
        rx
    }

    /// Relaxed atomic stores: the API reads them when asked.
    fn publish_person(&self) {
        let p = &self.person;
        let scripted = self.world.person() == PersonMode::Scripted;
        p.scripted.store(scripted, Ordering::Relaxed);
        let script_s = self.world.script_time_s().unwrap_or(f64::NAN);
        p.script_s_bits.store(script_s.to_bits(), Ordering::Relaxed);
        p.hand_held
            .store(self.world.hand_input().is_some(), Ordering::Relaxed);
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
        self.publish_person();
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
            robot_standing: {
                let [vx, vy, w] = sample.robot_velocity.map(|x| x as f32);
                tandem_core::go1::Mode::IDLE.standing([vx, vy, 0.0], w)
            },
            sensor_verdict: self.verdict,
            robot_velocity: sample.robot_velocity,
            sample_age_s: Some(sample.sample_age_s()),
            // The simulated robot is stepped in this tick.
            state_age_s: Some(0.0),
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
        // A scripted person waits at the script's start until the next
        // start: a reset never sets someone walking while the controller
        // is idle.
        self.world.hold_script();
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
        // A script held since a reset plays from this start on.
        self.world.start_script();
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
    use tandem_core::protocol::state::SimPerson;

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
        for k in 100..240 {
            tick(&mut b, k);
        }
        assert!(b.world.hand_input().is_some(), "held within the 500 ms");
        for k in 240..400 {
            tick(&mut b, k);
        }
        assert_eq!(b.world.hand_input(), None, "let go after 500 ms");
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

    /// After a reset the scripted person waits for the next
    /// start, however long the controller stays idle; the state reply says
    /// so, and says how far the script is once it plays.
    #[test]
    #[allow(clippy::float_cmp)] // exact: a held hand does not move at all
    fn a_reset_holds_the_scripted_person_until_the_next_start() {
        let (mut b, handle) = SimBackend::new(SimConfig::default()).expect("valid");
        let arc = Scenario::new(tandem_core::sim::ScenarioKind::Arc);
        assert!(handle.send(SimCommand::Scenario(arc)));
        tick(&mut b, 0);
        let r = handle.report();
        assert_eq!(r.person, SimPerson::Scripted);
        assert_eq!(r.scenario, tandem_core::sim::ScenarioKind::Arc);
        assert!(r.script_s.is_some(), "a new scenario plays at once");

        b.reset();
        let start = b.world.observe().hand_m;
        let idle_ticks = ((arc.start_delay_s + arc.move_time_s) / 0.002) as u32 + 100;
        for k in 1..idle_ticks {
            let reading = tick(&mut b, k);
            assert!(
                !reading.detached,
                "tick {k}: the idle person tore the object off"
            );
        }
        assert_eq!(b.world.observe().hand_m, start, "held while idle");
        assert_eq!(handle.report().script_s, None, "the reply says it waits");

        b.started(u64::from(idle_ticks), f64::from(idle_ticks) * 0.002);
        let moved = (0..((arc.start_delay_s + 0.5) / 0.002) as u32)
            .map(|k| tick(&mut b, idle_ticks + k))
            .count();
        assert!(moved > 0);
        assert_ne!(b.world.observe().hand_m, start, "plays from the start on");
        let s = handle.report().script_s.expect("playing");
        assert!((s - arc.start_delay_s - 0.5).abs() < 0.01, "{s}");
    }

    /// The sim's sensor samples at 10 Hz and holds: the age is the time
    /// since the held sample, 0 at a fresh one; the robot's velocity is
    /// the simulated robot's, following the command.
    #[test]
    fn ages_and_the_robot_velocity_are_the_simulated_ones() {
        let (mut b, _) = SimBackend::new(SimConfig::default()).expect("valid");
        b.command(&RobotCommand {
            velocity_body: [0.3, 0.0, 0.5],
            drive: tandem_core::control::DriveMode::Walk,
        });
        let mut oldest = 0.0_f64;
        for k in 0..500 {
            let r = tick(&mut b, k);
            let age = r.sample_age_s.expect("an age");
            if r.fresh {
                assert!(age.abs() < 1e-12, "tick {k}: fresh but {age}");
            }
            oldest = oldest.max(age);
            assert_eq!(r.state_age_s, Some(0.0));
        }
        assert!((oldest - 0.098).abs() < 1e-9, "held up to 98 ms: {oldest}");
        let r = tick(&mut b, 500);
        assert!(
            (r.robot_velocity[0] - 0.3).abs() < 0.01,
            "{:?}",
            r.robot_velocity
        );
        assert!(
            (r.robot_velocity[2] - 0.5).abs() < 0.01,
            "{:?}",
            r.robot_velocity
        );
    }

    #[test]
    fn the_operator_is_reported_with_a_held_hand() {
        let (mut b, handle) = SimBackend::new(SimConfig::default()).expect("valid");
        tick(&mut b, 0);
        let r = handle.report();
        assert_eq!(
            (r.person, r.hand_held, r.script_s),
            (SimPerson::Operator, false, None)
        );
        assert!(handle.send(SimCommand::Hand(HandInput {
            fx_n: 5.0,
            ..HandInput::default()
        })));
        tick(&mut b, 1);
        assert!(handle.report().hand_held);
    }
}
