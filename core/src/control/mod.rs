//! The pure part of the live control loop: the control state machine and
//! its one fault policy, the stop ramp, the tick schedule on the 2 ms grid
//! and the [`Supervisor`] that wraps the admittance controller with all of
//! them. The server's control thread only adds clocks and links around
//! [`Supervisor::tick`].
//!
//! ```
//! use tandem_core::control::{ControlMode, ControlRequest, EstopPress, EstopSource, Supervisor, SupervisorInput, SupervisorConfig};
//! use tandem_core::params::Params;
//!
//! let mut sup = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
//! sup.request(ControlRequest::Start).expect("idle → running");
//! let pull = SupervisorInput { u_h: [10.0, 0.0, 0.0], f: [-3.0; 4], dt_s: 0.002, ..SupervisorInput::default() };
//! let out = sup.tick(&pull);
//! assert_eq!(out.mode, ControlMode::Running);
//! assert!(out.command.velocity_body[0] > 0.0);
//! let press = EstopPress { seq: 1, source: EstopSource::Rest };
//! sup.request(ControlRequest::Estop(press)).expect("always allowed");
//! assert_eq!(sup.tick(&pull).command.velocity_body, [0.0; 3]);
//! // A reset must name the press it clears; it does not restart.
//! assert!(sup.request(ControlRequest::Reset { estop: None }).is_err());
//! sup.request(ControlRequest::Reset { estop: Some(1) }).expect("names it");
//! assert_eq!(sup.mode(), ControlMode::Idle);
//! ```

mod authority;
mod drive;
mod estop;
mod fault;
pub mod lag_watch;
mod link;
mod mode;
mod schedule;
mod shadow;
mod start_guard;
mod stop_ramp;
mod supervisor;

pub use authority::{AuthorityRefusal, AutomationArm, Role, may_reset, may_start, operator_only};
pub use drive::{DriveIntent, DriveLimits};
pub use estop::{EstopPress, EstopSource, reset_admissible};
pub use fault::{Fault, FaultAction, fault_policy};
pub use lag_watch::{LagEstimate, LagReport, LagSample, LagWarning, LagWatch};
pub use link::LinkStatus;
pub use mode::{ControlMode, ControlRequest, Refusal, TransitionRefused, transition};
pub use schedule::{TickPlan, TickSchedule};
pub use shadow::{ShadowGround, manual_admitted, sent_command, shadow_change};
pub use start_guard::StartGuard;
pub use stop_ramp::StopRamp;
pub use supervisor::{
    ControllerWhole, DriveMode, Estimators, RobotCommand, Supervisor, SupervisorConfig,
    SupervisorInput, SupervisorOutput, SupervisorSnapshot,
};
