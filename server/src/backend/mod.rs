//! The seam between the control loop and the world: a [`Backend`] gives the
//! latest sensor sample (sample-and-hold) and takes the robot command, once
//! per tick, on the control thread. The sim backend is the default; the
//! Go1 (UDP) + MIGHTY (serial) hardware backend plugs in here too.
//!
//! Rules for an implementation (the control thread is sacred): `read` and
//! `command` never block, never allocate and never log in steady state;
//! their only syscalls are link I/O (non-blocking sends, or reads of a
//! latest-value cell a link thread fills). Work that can block (serial
//! reads, UDP receive) lives on the backend's own named threads and hands
//! over through lock-free cells or rings.
//!
//! Their settings come validated from [`crate::config`] (`[sim]`, `[go1]`);
//! the configuration depends on no backend.

pub mod cup_side;
pub mod go1;
pub mod go1_status;
pub mod go2;
pub mod go2_status;
pub mod ros2_base;
pub mod sim;

use std::sync::Arc;

use tandem_core::control::{LinkStatus, RobotCommand};
use tandem_core::mighty::plausibility::Verdict;

pub use crate::config::BackendKind;

/// The time of the tick a backend is asked to serve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickTime {
    /// t_k (s) on the grid since the loop's epoch.
    pub t_s: f64,
    /// The dt (s) this tick integrates over (real elapsed, capped).
    pub dt_s: f64,
    /// CLOCK_MONOTONIC at wake-up (ns).
    pub now_ns: u64,
}

/// The latest sensor sample and the links' health, as of one tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorReading {
    /// Human wrench u_h in {B} (N, N, N·m), DESIGN §3.
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N), compression positive.
    pub f: [f64; 4],
    /// A new sample arrived since the previous tick (else this one is held).
    pub fresh: bool,
    /// The object is off the cup (sim: dropped; MIGHTY: vacuum lost).
    pub detached: bool,
    /// The robot's pose [x, y, θ] (m, m, rad) as the backend knows it.
    pub robot_pose: [f64; 3],
    /// The sensor link's health.
    pub sensor_link: LinkStatus,
    /// The robot link's health.
    pub robot_link: LinkStatus,
    /// The robot reports standing still (Go1: its mode and velocity,
    /// `tandem_core::go1::Mode::standing`; sim: the simulated robot at
    /// rest): what leaving shadow mode for live asks for.
    pub robot_standing: bool,
    /// The plausibility gate's verdict on the held sample (DESIGN §8).
    pub sensor_verdict: Verdict,
    /// The robot's reported body velocity [v_x, v_y, ω] in {B}.
    pub robot_velocity: [f64; 3],
    /// Age (s) of the held sample at this tick (from the reader's receive
    /// stamp); `None` before the first.
    pub sample_age_s: Option<f64>,
    /// Age (s) of the robot state at this tick; `None` before the first.
    pub state_age_s: Option<f64>,
}

/// What the API keeps of the backend it drives (each only for its kind).
#[derive(Debug, Default)]
pub struct BackendHandles {
    /// The sim's inbox.
    pub sim: Option<sim::SimHandle>,
    /// The hardware links' status and recorder.
    pub hardware: Option<go1::HardwareHandle>,
    /// The Go2 links' status.
    pub go2: Option<go2::Go2Handle>,
    /// The ROS 2 base's links' status.
    pub ros2_base: Option<ros2_base::Ros2BaseHandle>,
    /// Sim: the world's state at each start, for the recorder (the
    /// closed-loop what-if of a trial).
    pub sim_starts: Option<rtrb::Consumer<tandem_core::trial::closed_loop::SimStart>>,
}

/// Commands zero velocity from any thread, at any time, without locks:
/// what the panic hook calls when the control thread may be gone. For the
/// Go1 this is a pre-encoded zero `HighCmd` sent on a cloned socket.
pub trait EmergencyStop: Send + Sync {
    /// Sends (or forces) a zero-velocity command now.
    fn command_zero(&self);
}

/// A robot + sensor pair driven by the control thread.
pub trait Backend: Send + 'static {
    /// Which backend this is.
    fn kind(&self) -> BackendKind;

    /// The latest sensor sample for the tick at `time`. The sim advances
    /// its world by `time.dt_s` under the last command here.
    fn read(&mut self, time: &TickTime) -> SensorReading;

    /// Sends the tick's command (non-blocking).
    fn command(&mut self, command: &RobotCommand);

    /// `POST /api/control/reset`: clears what the backend can clear (the
    /// sim resets its world; hardware re-checks its links).
    fn reset(&mut self);

    /// The handle the panic hook uses.
    fn emergency_stop(&self) -> Arc<dyn EmergencyStop>;

    /// The loop accepted a start before tick `seq` at grid time `t_s`
    /// (before this tick's [`Backend::read`]): the sim hands a copy of its
    /// world, as that tick will step it, to the recorder. No allocation
    /// (a fixed ring; a full one drops).
    fn started(&mut self, _seq: u64, _t_s: f64) {}
}
