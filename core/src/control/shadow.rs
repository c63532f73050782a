//! Shadow mode: the controller runs on the live sensor and robot state
//! exactly as in a trial, its commands are computed, recorded and shown,
//! but the robot is sent only the stand command. So an operator pushes and
//! twists the object and sees what the robot would do before it does
//! anything.
//!
//! The loop owns the flag (DESIGN §8, one owner per state) and changes it
//! only on an operator's request, judged here against the tick it is
//! applied before; nothing else (a reconnect, a reset, a start or stop, an
//! e-stop, a fault) touches it. The stand replaces the command where the
//! command is sent ([`sent_command`]), after every path that makes one
//! (the admittance law, manual drive, the stop ramp, an e-stop), so none
//! of them can reach the robot in shadow.

use super::link::LinkStatus;
use super::mode::Refusal;
use super::supervisor::{DriveMode, RobotCommand};

/// What a change of shadow mode is judged on: the last tick the loop ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ShadowGround {
    /// The sensor link.
    pub sensor_link: LinkStatus,
    /// The robot link.
    pub robot_link: LinkStatus,
    /// The robot reports standing still (`Mode::standing` on the Go1; the
    /// simulated robot at rest on the sim).
    pub robot_standing: bool,
    /// What the controller commanded (walk while running, driving or
    /// ramping down; stand otherwise).
    pub commanded: DriveMode,
}

/// Whether shadow may go from `now` to `to` on `ground`. Asking for what
/// is in force is no change and always admitted. A change is refused while
/// the controller commands motion: entering would cut a walking robot to
/// stand without the stop ramp, leaving would step a standing robot to the
/// would-be velocity at once. Leaving for live is refused too while either
/// link is not ok (the robot would walk on a stale or lost reading) or the
/// robot does not stand still (lying down, damping, pushed or turning).
///
/// # Errors
/// The [`Refusal`] naming the rule; nothing changes then.
pub fn shadow_change(now: bool, to: bool, ground: &ShadowGround) -> Result<(), Refusal> {
    if now == to {
        return Ok(());
    }
    if ground.commanded == DriveMode::Walk {
        return Err(Refusal::ShadowWhileMoving);
    }
    if !to {
        if ground.sensor_link != LinkStatus::Ok || ground.robot_link != LinkStatus::Ok {
            return Err(Refusal::ShadowLinkNotOk);
        }
        if !ground.robot_standing {
            return Err(Refusal::ShadowRobotNotStanding);
        }
    }
    Ok(())
}

/// Whether manual drive may begin: not in shadow. A drive's would-be
/// command is the operator's own keys, so shadow has nothing to show for
/// it, and an operator who forgot shadow is on would take a robot that
/// does not move for a fault.
///
/// # Errors
/// [`Refusal::ManualInShadow`].
pub fn manual_admitted(shadow: bool) -> Result<(), Refusal> {
    if shadow {
        Err(Refusal::ManualInShadow)
    } else {
        Ok(())
    }
}

/// The command the robot is sent for the tick's `command`: the stand
/// command in shadow, whatever was computed.
#[must_use]
pub fn sent_command(command: &RobotCommand, shadow: bool) -> RobotCommand {
    if shadow { RobotCommand::STOP } else { *command }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ready() -> ShadowGround {
        ShadowGround {
            robot_standing: true,
            ..ShadowGround::default()
        }
    }

    #[test]
    fn leaving_for_live_is_refused_on_every_rule() {
        assert_eq!(shadow_change(true, false, &ready()), Ok(()));
        for (sensor, robot) in [
            (LinkStatus::Stale, LinkStatus::Ok),
            (LinkStatus::Down, LinkStatus::Ok),
            (LinkStatus::Ok, LinkStatus::Stale),
            (LinkStatus::Ok, LinkStatus::Down),
        ] {
            let g = ShadowGround {
                sensor_link: sensor,
                robot_link: robot,
                ..ready()
            };
            assert_eq!(
                shadow_change(true, false, &g),
                Err(Refusal::ShadowLinkNotOk),
                "{sensor:?} {robot:?}"
            );
        }
        let lying = ShadowGround {
            robot_standing: false,
            ..ready()
        };
        assert_eq!(
            shadow_change(true, false, &lying),
            Err(Refusal::ShadowRobotNotStanding)
        );
        let moving = ShadowGround {
            commanded: DriveMode::Walk,
            ..ready()
        };
        assert_eq!(
            shadow_change(true, false, &moving),
            Err(Refusal::ShadowWhileMoving)
        );
    }

    #[test]
    fn entering_is_refused_only_in_motion_and_no_change_is_always_admitted() {
        let down = ShadowGround {
            sensor_link: LinkStatus::Down,
            robot_link: LinkStatus::Down,
            robot_standing: false,
            commanded: DriveMode::Stand,
        };
        assert_eq!(shadow_change(false, true, &down), Ok(()));
        let moving = ShadowGround {
            commanded: DriveMode::Walk,
            ..down
        };
        assert_eq!(
            shadow_change(false, true, &moving),
            Err(Refusal::ShadowWhileMoving)
        );
        for now in [false, true] {
            assert_eq!(shadow_change(now, now, &moving), Ok(()));
        }
    }

    #[test]
    fn in_shadow_every_command_is_sent_as_stand() {
        let walk = RobotCommand {
            velocity_body: [0.4, -0.2, 0.5],
            drive: DriveMode::Walk,
        };
        assert_eq!(sent_command(&walk, true), RobotCommand::STOP);
        assert_eq!(sent_command(&walk, false), walk);
        assert_eq!(manual_admitted(true), Err(Refusal::ManualInShadow));
        assert_eq!(manual_admitted(false), Ok(()));
    }
}
