//! The one fault policy: every abnormal condition the loop can see, and
//! what it does about each, chosen in this one place.

use serde::{Deserialize, Serialize};

/// An abnormal condition seen in a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// The tick woke a whole period or more late (periods were skipped).
    Overrun,
    /// f_m ≤ 0: the holding margin is gone but the object is still held.
    BarrierViolated,
    /// The sensor sample held a non-finite value (the controller refused it).
    InputRejected,
    /// No new sensor sample for longer than the stale limit.
    SensorStale,
    /// The sensor link is down.
    SensorDown,
    /// The robot link is down (no state from the robot).
    RobotLinkDown,
    /// The object left the cup.
    Detached,
}

/// What the loop does about a fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultAction {
    /// Keep going (the condition is counted and visible in telemetry).
    Continue,
    /// Command zero for this tick, stay in the state.
    Hold,
    /// Ramp the command to zero and go idle.
    Stop,
    /// Zero velocity now (the admittance state is zeroed) and go idle; not
    /// latched: start again once the link is back.
    Halt,
    /// Zero velocity now, latched until a reset.
    Latch,
}

/// The policy. Ordered by severity, so a tick with several faults takes
/// the most severe action.
#[must_use]
pub const fn fault_policy(fault: Fault) -> FaultAction {
    match fault {
        // Late ticks integrate the real dt (exact ZOH); the margin is the
        // barrier's own job.
        Fault::Overrun | Fault::BarrierViolated => FaultAction::Continue,
        // One bad sample: the controller already zeroed its state.
        Fault::InputRejected => FaultAction::Hold,
        // Without fresh forces the admittance law follows a force nobody
        // applies any more, and without the robot's state nobody knows
        // what it does: zero at once (issue 6: zero-velocity HighCmds
        // within 3 ticks of the 300 ms sensor limit; the robot's own
        // velocity loop, ~0.1 s, smooths the step).
        Fault::SensorStale | Fault::SensorDown | Fault::RobotLinkDown => FaultAction::Halt,
        // The person no longer leads anything.
        Fault::Detached => FaultAction::Latch,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn severities() {
        assert_eq!(fault_policy(Fault::Overrun), FaultAction::Continue);
        assert_eq!(fault_policy(Fault::InputRejected), FaultAction::Hold);
        assert_eq!(fault_policy(Fault::SensorStale), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::SensorDown), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::RobotLinkDown), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::Detached), FaultAction::Latch);
        assert!(FaultAction::Latch > FaultAction::Halt && FaultAction::Halt > FaultAction::Stop);
        assert!(FaultAction::Stop > FaultAction::Hold);
    }
}
