//! The supervisor: the admittance controller inside the control state
//! machine, the fault policy and the stop ramp. One call per tick; pure.

use serde::{Deserialize, Serialize};

use super::drive::{DriveIntent, DriveLimits};
use super::estop::EstopPress;
use super::fault::{Fault, FaultAction, fault_policy, scrub_non_finite};
use super::link::LinkStatus;
use super::mode::{ControlMode, ControlRequest, TransitionRefused, transition};
use super::start_guard::StartGuard;
use super::stop_ramp::StopRamp;
use crate::admittance::damping;
use crate::admittance::{Controller, ControllerInput, ControllerState, TickOutput};
use crate::barrier;
use crate::mighty::plausibility::Verdict;
use crate::params::{ParamError, Params};

/// What the robot link is told to do with the velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DriveMode {
    /// Walk at the commanded body velocity (Go1 mode 2).
    Walk,
    /// Stand still (Go1 mode 0); the velocity is zero.
    #[default]
    Stand,
}

/// The command of one tick to the robot link.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RobotCommand {
    /// [v_x, v_y, ω] in {B} (m/s, m/s, rad/s).
    pub velocity_body: [f64; 3],
    /// Walk or stand.
    pub drive: DriveMode,
}

impl RobotCommand {
    /// Zero velocity, standing.
    pub const STOP: Self = Self {
        velocity_body: [0.0; 3],
        drive: DriveMode::Stand,
    };
}

/// One tick's inputs: the held sensor sample and the links' health.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SupervisorInput {
    /// Human wrench u_h in {B} (N, N, N·m).
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N).
    pub f: [f64; 4],
    /// The dt (s) this tick integrates over.
    pub dt_s: f64,
    /// The object has left the cup (sim: dropped; MIGHTY: vacuum lost).
    pub detached: bool,
    /// The sensor link.
    pub sensor_link: LinkStatus,
    /// The robot link.
    pub robot_link: LinkStatus,
    /// The plausibility gate's verdict on the held sample (DESIGN §8):
    /// rejected holds zero, implausible halts.
    pub sensor_verdict: Verdict,
    /// Grid periods skipped before this tick (it woke that many whole
    /// periods late; `TickPlan::skipped`): more than 0 raises
    /// [`Fault::Overrun`] when the tick has no worse fault.
    pub skipped_periods: u64,
    /// The recorder cannot write the trial: raises
    /// [`Fault::RecordingFailed`] when the tick has no worse fault.
    pub recording_failed: bool,
    /// The operator's newest valid drive message and its age on the tick
    /// clock (manual drive); `None` when there is none since
    /// the drive began.
    pub drive: Option<DriveIntent>,
}

impl SupervisorInput {
    /// The verdict the fault policy acts on: the gate's, or a rejection
    /// when the sample or `dt` is not a number the controller takes (the
    /// supervisor treats both alike, [`Fault::InputRejected`]). A record
    /// carries this one, so a replay from the record's cleaned numbers
    /// takes the same decisions.
    #[must_use]
    pub fn verdict_in_effect(&self) -> Verdict {
        let finite = self.u_h.iter().chain(&self.f).all(|x| x.is_finite());
        if self.sensor_verdict == Verdict::Accepted
            && !(finite && self.dt_s.is_finite() && self.dt_s > 0.0)
        {
            return Verdict::Rejected(crate::mighty::plausibility::Rejection {
                reason: crate::mighty::plausibility::RejectReason::NonFinite,
                field: crate::mighty::plausibility::SampleField::FX,
            });
        }
        self.sensor_verdict
    }
}

/// Settings of the supervisor that are not controller parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct SupervisorConfig {
    /// The stop ramp's deceleration limits.
    pub stop_ramp: StopRamp,
    /// Manual drive's limits and lease (absent in trial files written
    /// before manual drive: the defaults).
    #[serde(default)]
    pub drive: DriveLimits,
    /// The wrench a start may begin under; `None` starts under any (the
    /// default here, and so in trial files written before the guard: a
    /// replay takes the decisions the trial took). The server sets it from
    /// `[control]`.
    #[serde(default)]
    pub start_guard: Option<StartGuard>,
}

/// One tick's result.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SupervisorOutput {
    /// What to send to the robot.
    pub command: RobotCommand,
    /// Every signal of the tick (v is the commanded velocity).
    pub tick: TickOutput,
    /// The state after the tick.
    pub mode: ControlMode,
    /// The object is off (latched until a reset).
    pub detached: bool,
    /// The most severe fault of the tick, if any.
    pub fault: Option<Fault>,
    /// The controller's estimators after the tick: with v, E and pose
    /// (in `tick`) the whole state a trial's start snapshot carries.
    pub estimators: Estimators,
}

/// The controller inside the state machine. Its state serialises through
/// the controller's, so a run can be recorded and replayed.
#[derive(Debug, Clone, PartialEq)]
pub struct Supervisor {
    controller: Controller,
    mode: ControlMode,
    config: SupervisorConfig,
    detached: bool,
    /// The latest e-stop press applied (DESIGN §8): a latch is cleared
    /// only by a reset that names it.
    latest_estop: Option<EstopPress>,
    /// The last tick's u_h: what a start is judged on.
    held_u_h: [f64; 3],
}

impl Supervisor {
    /// An idle supervisor at rest.
    ///
    /// # Errors
    /// The first parameter that breaks its rule.
    pub fn new(params: Params, config: SupervisorConfig) -> Result<Self, ParamError> {
        Ok(Self {
            controller: Controller::new(params)?,
            mode: ControlMode::Idle,
            config,
            detached: false,
            latest_estop: None,
            held_u_h: [0.0; 3],
        })
    }

    /// The settings it was made with.
    #[must_use]
    pub fn config(&self) -> &SupervisorConfig {
        &self.config
    }

    /// The state.
    #[must_use]
    pub fn mode(&self) -> ControlMode {
        self.mode
    }

    /// The parameters in force.
    #[must_use]
    pub fn params(&self) -> &Params {
        self.controller.params()
    }

    /// The controller's state (v, E, pose).
    #[must_use]
    pub fn controller_state(&self) -> &ControllerState {
        self.controller.state()
    }

    /// Swaps in a whole parameter set for the next tick; the admittance
    /// state is kept. An invalid set changes nothing.
    ///
    /// # Errors
    /// The first parameter that breaks its rule.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        self.controller.set_params(params)
    }

    /// The latest e-stop press applied, latched or already reset.
    #[must_use]
    pub fn latest_estop(&self) -> Option<EstopPress> {
        self.latest_estop
    }

    /// Applies an operator request (effective from the next tick). Reset
    /// also clears the controller state and the detachment latch; e-stop
    /// zeroes the admittance state at once and becomes the latest press
    /// (an older press than the latest, seen late, changes nothing but the
    /// state). The rules are [`transition`]'s.
    ///
    /// # Errors
    /// [`TransitionRefused`]; nothing changes then.
    pub fn request(&mut self, request: ControlRequest) -> Result<ControlMode, TransitionRefused> {
        let next = transition(self.mode, request, self.latest_estop.map(|p| p.seq))?;
        if request == ControlRequest::Start
            && next == ControlMode::Running
            && self
                .config
                .start_guard
                .is_some_and(|g| !g.admits(self.held_u_h))
        {
            return Err(TransitionRefused {
                from: self.mode,
                request,
                refusal: super::Refusal::Preloaded,
            });
        }
        match request {
            ControlRequest::Reset { .. } => {
                self.controller.reset();
                self.detached = false;
            }
            ControlRequest::Estop(press) => {
                self.controller.halt();
                if self.latest_estop.is_none_or(|p| press.seq > p.seq) {
                    self.latest_estop = Some(press);
                }
            }
            ControlRequest::Start | ControlRequest::Stop | ControlRequest::Manual => {}
        }
        self.mode = next;
        Ok(next)
    }

    /// Applies the e-stop word the server's e-stop signal holds (packed
    /// [`EstopPress`]) when it names a press newer than the latest one.
    /// The control thread calls it after the tick's queued requests, so an
    /// e-stop pressed before any of them was sent wins over all of them.
    /// Returns the press when one was applied.
    pub fn observe_estop(&mut self, word: u64) -> Option<EstopPress> {
        let press = EstopPress::unpack(word)?;
        if self.latest_estop.is_some_and(|p| p.seq >= press.seq) {
            return None;
        }
        // E-stop is allowed from every state.
        self.request(ControlRequest::Estop(press)).ok()?;
        Some(press)
    }

    /// One tick. Running: the admittance law (DESIGN §3). Idle: the command
    /// ramps to zero. Manual: toward the operator's target within the
    /// drive's limits while its lease holds, else a ramp to idle.
    /// E-stopped or detached: zero. In every state the
    /// barrier and ζ are evaluated for telemetry, and E and the pose
    /// integrate the command actually sent. The fault policy
    /// ([`fault_policy`]) is carried out first (`react_to_faults`):
    /// a rejected or non-finite sample holds zero (the admittance state is
    /// zeroed, the mode stays), a stale or down link halts, a detachment
    /// latches. A non-finite output is never sent: zero is, and the loop
    /// halts ([`Fault::NonFiniteOutput`]). The tick reports its most severe
    /// fault; a barrier violation, then an overrun, only when there is no
    /// worse one.
    pub fn tick(&mut self, input: &SupervisorInput) -> SupervisorOutput {
        self.held_u_h = input.u_h;
        let worst = self.react_to_faults(input);
        let mut fault = worst.map(|(_, f)| f);
        let hold = worst.is_some_and(|(a, _)| a == FaultAction::Hold);
        let mut tick = match self.mode {
            ControlMode::Running if hold => {
                // The reaction zeroed the admittance state: command zero.
                let mut held = self.coast(input, [0.0; 3]);
                held.input_rejected = true;
                held
            }
            ControlMode::Running => self.controller.step(&ControllerInput {
                u_h: input.u_h,
                f: input.f,
                dt_s: input.dt_s,
            }),
            ControlMode::Idle => {
                let v = self
                    .config
                    .stop_ramp
                    .step(self.controller.state().v, input.dt_s);
                self.coast(input, v)
            }
            ControlMode::Manual => match input.drive.filter(|d| d.holds(&self.config.drive)) {
                // The deadman holds: toward the operator's target at the
                // drive's acceleration, within its caps and never past the
                // admittance limits in force.
                Some(d) => {
                    let drive = self.config.drive.capped_by(self.controller.params());
                    let v = drive.step(self.controller.state().v, d.v, input.dt_s);
                    self.coast(input, v)
                }
                // The lease is lost (or never came): ramp down as a stop
                // does, from this tick, and the drive is over.
                None => {
                    self.mode = ControlMode::Idle;
                    let v = self
                        .config
                        .stop_ramp
                        .step(self.controller.state().v, input.dt_s);
                    self.coast(input, v)
                }
            },
            ControlMode::Estopped | ControlMode::Detached => self.coast(input, [0.0; 3]),
        };
        if fault.is_none() && tick.barrier_violated {
            fault = Some(Fault::BarrierViolated);
        }
        if fault.is_none() && input.recording_failed {
            fault = Some(Fault::RecordingFailed);
        }
        if fault.is_none() && input.skipped_periods > 0 {
            fault = Some(Fault::Overrun);
        }
        if scrub_non_finite(&mut tick) {
            // Zero on every axis, not only the non-finite ones: a command
            // with one axis lost is not the one the law asked for.
            tick.v = [0.0; 3];
            self.halt_non_finite();
            if worst.is_none_or(|(a, _)| a < fault_policy(Fault::NonFiniteOutput)) {
                fault = Some(Fault::NonFiniteOutput);
            }
        }
        let drive = if matches!(self.mode, ControlMode::Running | ControlMode::Manual)
            || (self.mode == ControlMode::Idle && !StopRamp::at_rest(&tick.v))
        {
            DriveMode::Walk
        } else {
            DriveMode::Stand
        };
        if drive == DriveMode::Stand {
            tick.v = [0.0; 3];
        }
        SupervisorOutput {
            command: RobotCommand {
                velocity_body: tick.v,
                drive,
            },
            tick,
            mode: self.mode,
            detached: self.detached,
            fault,
            estimators: self.controller.whole().1,
        }
    }

    /// [`Fault::NonFiniteOutput`]'s halt: out of running, v = 0, and the
    /// state's non-finite parts (E, pose) zeroed so the next tick starts
    /// from numbers again.
    fn halt_non_finite(&mut self) {
        if matches!(self.mode, ControlMode::Running | ControlMode::Manual) {
            self.mode = ControlMode::Idle;
        }
        let mut s = *self.controller.state();
        s.v = [0.0; 3];
        for x in s.pose.iter_mut().chain(std::iter::once(&mut s.energy_j)) {
            if !x.is_finite() {
                *x = 0.0;
            }
        }
        self.controller.set_state(s);
    }

    /// The fault policy carried out before the tick's control step: acts
    /// on the most severe fault of the inputs (the first seen of equal
    /// severity) and returns it with its action. A sample the controller
    /// would refuse (non-finite, or dt ≤ 0) is [`Fault::InputRejected`]
    /// here, so the policy's hold is the one that holds it.
    fn react_to_faults(&mut self, input: &SupervisorInput) -> Option<(FaultAction, Fault)> {
        let mut worst: Option<(FaultAction, Fault)> = None;
        let mut consider = |fault: Fault| {
            let action = fault_policy(fault);
            if worst.is_none_or(|(a, _)| action > a) {
                worst = Some((action, fault));
            }
        };
        if input.detached {
            consider(Fault::Detached);
        }
        match input.sensor_link {
            LinkStatus::Ok => {}
            LinkStatus::Stale => consider(Fault::SensorStale),
            LinkStatus::Down => consider(Fault::SensorDown),
        }
        if input.robot_link != LinkStatus::Ok {
            consider(Fault::RobotLinkDown);
        }
        match input.sensor_verdict {
            Verdict::Accepted => {}
            Verdict::Rejected(_) => consider(Fault::InputRejected),
            Verdict::Implausible(_) => consider(Fault::SensorImplausible),
        }
        let finite = input.u_h.iter().chain(&input.f).all(|x| x.is_finite());
        if !(finite && input.dt_s.is_finite() && input.dt_s > 0.0) {
            consider(Fault::InputRejected);
        }
        let (action, fault) = worst?;
        match action {
            FaultAction::Continue => {}
            FaultAction::Hold => {
                // Zero this tick's command (the tick coasts at zero)
                // and the admittance state, so the next good sample starts
                // from rest. Idle keeps ramping down (it does not use the
                // sample); e-stopped and detached command zero already.
                if self.mode == ControlMode::Running {
                    self.controller.halt();
                }
            }
            FaultAction::Halt => {
                // A stalled or lost link ends manual drive as it ends
                // the admittance law.
                if matches!(self.mode, ControlMode::Running | ControlMode::Manual) {
                    self.mode = ControlMode::Idle;
                }
                self.controller.halt();
            }
            FaultAction::Latch => {
                self.detached = true;
                self.controller.halt();
                if self.mode != ControlMode::Estopped {
                    self.mode = ControlMode::Detached;
                }
            }
        }
        Some((action, fault))
    }

    /// A tick outside the admittance law: the command is `v`; ζ, the
    /// barrier, P, E and the pose are computed as in DESIGN §3 steps 1–3
    /// and 6 so telemetry stays continuous.
    fn coast(&mut self, input: &SupervisorInput, v: [f64; 3]) -> TickOutput {
        let clean = |x: f64| if x.is_finite() { x } else { 0.0 };
        let u_h = input.u_h.map(clean);
        let f = input.f.map(clean);
        let dt_s = if input.dt_s.is_finite() && input.dt_s > 0.0 {
            input.dt_s
        } else {
            0.0
        };
        let p = *self.controller.params();
        let mut s = *self.controller.state();
        let power_w: f64 = s.v.iter().zip(u_h).map(|(v, u)| v * u).sum();
        let zeta = damping::zeta(power_w, &p);
        let bar = barrier::evaluate(&f, &p);
        s.energy_j += power_w * dt_s;
        let (sin, cos) = s.pose[2].sin_cos();
        s.pose[0] += (cos * v[0] - sin * v[1]) * dt_s;
        s.pose[1] += (sin * v[0] + cos * v[1]) * dt_s;
        s.pose[2] += v[2] * dt_s;
        s.v = v;
        self.controller.set_state(s);
        self.controller.follow_command(v[2], dt_s);
        TickOutput {
            v,
            u_h,
            u: [u_h[0], u_h[1], u_h[2]],
            power_w,
            zeta,
            f,
            f_m: bar.f_m,
            w: bar.w,
            dw_dfm: bar.dw_dfm,
            f_v: 0.0,
            energy_j: s.energy_j,
            pose: s.pose,
            barrier_violated: bar.violated,
            f_hat: f,
            f_hat_m: bar.f_m,
            input_rejected: false,
            dt_s,
        }
    }
}

mod snapshot;
pub use snapshot::{ControllerWhole, Estimators, SupervisorSnapshot};

#[cfg(test)]
mod tests;

#[cfg(test)]
mod drive_tests;

#[cfg(test)]
mod start_tests;
