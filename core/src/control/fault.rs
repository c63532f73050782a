//! The one fault policy: every abnormal condition the loop can see, and
//! what it does about each, chosen in this one place.

use serde::{Deserialize, Serialize};

use crate::admittance::TickOutput;

/// An abnormal condition seen in a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    /// The tick woke a whole period or more late (periods were skipped):
    /// the alarm of a tick with no worse fault
    /// ([`super::SupervisorInput::skipped_periods`]).
    Overrun,
    /// f_m ≤ 0: the holding margin is gone but the object is still held.
    BarrierViolated,
    /// The recorder cannot write the trial (a full disk, a lost mount):
    /// what happens now is not recorded. The stop it causes (or not, with
    /// `[recordings] on_failure = "continue"`) is the server's, sent like
    /// the operator's; the loop only shows the alarm.
    RecordingFailed,
    /// The sensor sample was refused: the plausibility gate rejected it
    /// (`tandem_core::mighty::plausibility`, DESIGN §8) or it held a non-finite
    /// value (the controller refused it). The loop holds zero meanwhile.
    InputRejected,
    /// No new sensor sample for longer than the stale limit.
    SensorStale,
    /// The plausibility gate rejected several samples in a row: as good as
    /// no sensor at all.
    SensorImplausible,
    /// The controller produced a non-finite number (v, power, energy, pose
    /// …): it is never sent or recorded; zero is.
    NonFiniteOutput,
    /// The sensor link is down.
    SensorDown,
    /// The robot link is down (no state from the robot).
    RobotLinkDown,
    /// The object left the cup.
    Detached,
}

/// What the loop does about a fault, carried out by the supervisor's fault
/// reaction, before the tick's control step, in one place.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultAction {
    /// Keep going (the condition is counted and visible in telemetry).
    Continue,
    /// Command zero for this tick and zero the admittance state, stay in
    /// the state (while running; the idle ramp does not use the sample,
    /// e-stopped and detached command zero anyway).
    Hold,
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
        // A recorder that cannot write does not change what the robot
        // should do; the server stops the trial as the operator would.
        Fault::Overrun | Fault::BarrierViolated | Fault::RecordingFailed => FaultAction::Continue,
        // One bad sample: zero while it is the latest (the admittance state
        // is zeroed); the next good sample goes on.
        Fault::InputRejected => FaultAction::Hold,
        // Without fresh forces the admittance law follows a force nobody
        // applies any more, and without the robot's state nobody knows
        // what it does: zero at once (zero-velocity HighCmds
        // within 3 ticks of the 300 ms sensor limit; the robot's own
        // velocity loop, ~0.1 s, smooths the step).
        // The same for a sensor whose samples keep failing the gate, and for
        // a controller whose output is no number (DESIGN §8).
        Fault::SensorStale
        | Fault::SensorImplausible
        | Fault::SensorDown
        | Fault::RobotLinkDown
        | Fault::NonFiniteOutput => FaultAction::Halt,
        // The person no longer leads anything.
        Fault::Detached => FaultAction::Latch,
    }
}

/// Replaces every non-finite number of a tick's output by zero, the
/// command included, and says whether there was one (a
/// [`Fault::NonFiniteOutput`]): no NaN is sent or recorded.
pub(super) fn scrub_non_finite(tick: &mut TickOutput) -> bool {
    let mut found = false;
    let mut clean = |x: &mut f64| {
        if !x.is_finite() {
            *x = 0.0;
            found = true;
        }
    };
    let t = tick;
    for x in t.v.iter_mut().chain(&mut t.u_h).chain(&mut t.u) {
        clean(x);
    }
    for x in t.f.iter_mut().chain(&mut t.pose).chain(&mut t.f_hat) {
        clean(x);
    }
    for x in [
        &mut t.power_w,
        &mut t.zeta,
        &mut t.f_m,
        &mut t.f_hat_m,
        &mut t.w,
        &mut t.dw_dfm,
        &mut t.f_v,
        &mut t.energy_j,
        &mut t.dt_s,
    ] {
        clean(x);
    }
    if found {
        t.v = [0.0; 3];
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn severities() {
        assert_eq!(fault_policy(Fault::Overrun), FaultAction::Continue);
        assert_eq!(fault_policy(Fault::InputRejected), FaultAction::Hold);
        assert_eq!(fault_policy(Fault::SensorStale), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::SensorImplausible), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::NonFiniteOutput), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::SensorDown), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::RobotLinkDown), FaultAction::Halt);
        assert_eq!(fault_policy(Fault::Detached), FaultAction::Latch);
        assert!(FaultAction::Latch > FaultAction::Halt && FaultAction::Halt > FaultAction::Hold);
        assert!(FaultAction::Hold > FaultAction::Continue);
    }

    #[test]
    fn scrubbing_zeroes_every_non_finite_number_and_the_command() {
        let mut tick = TickOutput {
            v: [0.3, 0.0, 0.1],
            ..TickOutput::default()
        };
        assert!(!scrub_non_finite(&mut tick), "finite: untouched");
        assert_eq!(tick.v, [0.3, 0.0, 0.1]);
        let poisons: [fn(&mut TickOutput); 20] = [
            |t| t.v[0] = f64::NAN,
            |t| t.v[1] = f64::INFINITY,
            |t| t.v[2] = f64::NAN,
            |t| t.u_h[0] = f64::NAN,
            |t| t.u_h[1] = f64::NEG_INFINITY,
            |t| t.u_h[2] = f64::NAN,
            |t| t.u[1] = f64::NAN,
            |t| t.f[0] = f64::NAN,
            |t| t.f[3] = f64::INFINITY,
            |t| t.pose[0] = f64::NAN,
            |t| t.pose[2] = f64::INFINITY,
            |t| t.power_w = f64::INFINITY,
            |t| t.zeta = f64::NAN,
            |t| t.f_m = f64::NAN,
            |t| t.w = f64::INFINITY,
            |t| t.dw_dfm = f64::NAN,
            |t| t.f_v = f64::NAN,
            |t| t.energy_j = f64::INFINITY,
            |t| t.dt_s = f64::NAN,
            |t| t.pose[1] = f64::NAN,
        ];
        for (poison, set) in poisons.iter().enumerate() {
            let mut tick = TickOutput {
                v: [0.3, 0.0, 0.1],
                ..TickOutput::default()
            };
            set(&mut tick);
            assert!(scrub_non_finite(&mut tick), "slot {poison}");
            assert_eq!(tick.v, [0.0; 3], "slot {poison}: the command is zero");
            let json = serde_json::to_string(&tick).expect("ser");
            assert!(!json.contains("null"), "slot {poison}: {json}");
        }
    }
}
