//! The telemetry record of one control tick (the WebSocket's wire format,
//! DESIGN §6 names where they exist), the batching of consecutive records
//! into messages, and decimation for clients that asked for a lower rate.
//! Pure: the server's fan-out and the dashboard both use these types.

use serde::{Deserialize, Serialize};

use crate::control::{ControlMode, EstopPress, Fault, LinkStatus, SupervisorOutput};
use crate::mighty::plausibility::Verdict;
use crate::params::{BapMode, DampingMode, Params};

/// Version of the WebSocket message schema (`hello.schema_version`).
pub const SCHEMA_VERSION: u32 = 1;

/// Most ticks in one telemetry message: 10 ticks = 20 ms at 2 ms.
pub const MAX_TICKS_PER_MESSAGE: usize = 10;

/// One tick, as streamed. `Copy` and fixed-size: the control thread fills
/// one per tick into a lock-free ring without allocating.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
pub struct TelemetryRecord {
    /// Grid index k of the tick (t = k · period).
    pub seq: u64,
    /// t_k (s): the tick's scheduled time on the 2 ms grid since start.
    pub t: f64,
    /// The dt (s) the tick integrated over (real elapsed time, capped).
    pub dt: f64,
    /// The command v_{k+1} (m/s, m/s, rad/s) in {B}.
    pub v: [f64; 3],
    /// Human wrench u_h (N, N, N·m) in {B}.
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N).
    pub f: [f64; 4],
    /// Margin f_m (N).
    pub f_m: f64,
    /// Barrier potential W (J).
    #[serde(rename = "W")]
    pub w: f64,
    /// ∂W/∂f_m.
    #[serde(rename = "dW_dfm")]
    pub dw_dfm: f64,
    /// BAP torque F_v,z (N·m) applied.
    #[serde(rename = "F_v")]
    pub f_v: f64,
    /// Damping factor ζ_k.
    pub zeta: f64,
    /// P_k = v_k · u_h (W).
    pub power: f64,
    /// E_{k+1} (J).
    pub energy: f64,
    /// Controller pose [x, y, θ] (m, m, rad), integrated from the commands.
    pub pose: [f64; 3],
    /// The robot's own pose [x, y, θ] as the backend reports it.
    pub robot_pose: [f64; 3],
    /// The object has left the cup.
    pub detached: bool,
    /// f_m ≤ 0.
    pub barrier_violated: bool,
    /// The control state after the tick.
    pub control: ControlMode,
    /// BAP on (the parameter in force this tick).
    pub bap: bool,
    /// Damping mode in force this tick.
    pub damping_mode: DampingMode,
    /// The robot link.
    pub robot_link: LinkStatus,
    /// The sensor link.
    pub sensor_link: LinkStatus,
    /// A new sensor sample arrived for this tick (else it was held).
    pub sample_fresh: bool,
    /// The tick's most severe fault (the alarm: `sensor_stale`,
    /// `robot_link_down`, `detached`, …), `null` when none.
    pub fault: Option<Fault>,
    /// Sequence number of the last operator command (start, stop, params…)
    /// the loop had processed (applied, refused or skipped as withdrawn)
    /// by this tick.
    pub cmd_seq: u64,
    /// The latest e-stop press the loop has applied (number and source),
    /// latched or already reset; `null` before the first. A reset of an
    /// e-stop names this `seq` (DESIGN §8).
    #[serde(default)]
    pub estop: Option<EstopPress>,
    /// Which parameter set was in force: the sequence number of the
    /// command that carried it (0: the set the server started with).
    /// `GET /api/params` returns that set.
    #[serde(default)]
    pub params_seq: u64,
    /// The verdict the tick acted on: the plausibility gate's on the held
    /// sample, or a rejection of a sample or dt that is not a number
    /// ([`crate::control::SupervisorInput::verdict_in_effect`]).
    #[serde(default)]
    pub verdict: Verdict,
    /// Grid periods skipped before this tick (the loop woke that late).
    #[serde(default)]
    pub skipped: u64,
    /// The backend's own detachment signal this tick (sim: the object
    /// dropped; MIGHTY: vacuum lost), before the supervisor's latch.
    #[serde(default)]
    pub cup_detached: bool,
    /// f_min (N) in force this tick: the chamber-force floor the barrier
    /// keeps the forces above (paper Fig. 7 draws it beside f_1..f_4).
    #[serde(default)]
    pub f_min: f64,
    /// f̂ (N): the predictive BAP's predicted chamber forces.
    #[serde(default)]
    pub f_hat: [f64; 4],
    /// f̂_m (N): their margin h(f̂) − f_min.
    #[serde(default)]
    pub f_hat_m: f64,
    /// Which forces the barrier read this tick: the held sample
    /// (`paper`) or f̂ (`predictive`); in force like `bap`.
    #[serde(default)]
    pub bap_mode: BapMode,
    /// Shadow mode was in force this tick: the command fields (`v`, the
    /// mode's walk or stand) are what the controller would command, and
    /// the robot was sent only the stand command (docs/hardware.md).
    #[serde(default)]
    pub shadow: bool,
    /// The robot's body velocity [v_x, v_y, ω] in {B} (m/s, m/s, rad/s)
    /// as the backend reports it (Go1: the HighState's `velocity` and
    /// `yawSpeed`; sim: the simulated robot's): with `v` it is what the
    /// robot's measured lag is fitted to ([`crate::control::lag_watch`]).
    #[serde(default)]
    pub robot_velocity: [f64; 3],
    /// Age (s) of the sensor sample the tick held: from the moment the
    /// link's reader took it (a monotonic stamp) to the tick's clock read;
    /// grows by the tick between samples. `null` before the first sample.
    #[serde(default)]
    pub sample_age: Option<f64>,
    /// Age (s) of the robot state the tick saw, likewise (Go1: the newest
    /// good HighState; sim: 0, its robot is stepped in the tick). `null`
    /// before the first.
    #[serde(default)]
    pub state_age: Option<f64>,
    /// The controller's estimators after the tick (the predictor and the
    /// online estimate): carried to the recorder, which puts the last
    /// ones before a trial into its start snapshot. Not on the wire.
    #[serde(skip)]
    #[schemars(skip)]
    pub estimators: crate::control::Estimators,
}

/// What a backend reports beside the sensor sample, for the record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RecordContext {
    /// Grid index of the tick.
    pub seq: u64,
    /// Grid period (s).
    pub period_s: f64,
    /// The robot's pose.
    pub robot_pose: [f64; 3],
    /// Robot link.
    pub robot_link: LinkStatus,
    /// Sensor link.
    pub sensor_link: LinkStatus,
    /// New sample this tick.
    pub sample_fresh: bool,
    /// Last processed command.
    pub cmd_seq: u64,
    /// The latest e-stop press applied.
    pub estop: Option<EstopPress>,
    /// The applied parameter set's sequence number.
    pub params_seq: u64,
    /// The verdict the tick acted on.
    pub verdict: Verdict,
    /// Grid periods skipped before the tick.
    pub skipped: u64,
    /// The backend's detachment signal.
    pub cup_detached: bool,
    /// Shadow mode in force.
    pub shadow: bool,
    /// The robot's reported body velocity.
    pub robot_velocity: [f64; 3],
    /// Age of the held sensor sample (s).
    pub sample_age: Option<f64>,
    /// Age of the robot state (s).
    pub state_age: Option<f64>,
}

impl TelemetryRecord {
    /// The record of a supervisor tick.
    #[must_use]
    pub fn new(out: &SupervisorOutput, params: &Params, ctx: &RecordContext) -> Self {
        let t = &out.tick;
        Self {
            seq: ctx.seq,
            t: ctx.seq as f64 * ctx.period_s,
            dt: t.dt_s,
            v: out.command.velocity_body,
            u_h: t.u_h,
            f: t.f,
            f_m: t.f_m,
            w: t.w,
            dw_dfm: t.dw_dfm,
            f_v: t.f_v,
            zeta: t.zeta,
            power: t.power_w,
            energy: t.energy_j,
            pose: t.pose,
            robot_pose: ctx.robot_pose,
            detached: out.detached,
            barrier_violated: t.barrier_violated,
            control: out.mode,
            bap: params.bap,
            damping_mode: params.damping_mode,
            robot_link: ctx.robot_link,
            sensor_link: ctx.sensor_link,
            sample_fresh: ctx.sample_fresh,
            fault: out.fault,
            cmd_seq: ctx.cmd_seq,
            estop: ctx.estop,
            params_seq: ctx.params_seq,
            verdict: ctx.verdict,
            skipped: ctx.skipped,
            cup_detached: ctx.cup_detached,
            f_min: params.f_min,
            f_hat: t.f_hat,
            f_hat_m: t.f_hat_m,
            bap_mode: params.bap_mode,
            shadow: ctx.shadow,
            robot_velocity: ctx.robot_velocity,
            sample_age: ctx.sample_age,
            state_age: ctx.state_age,
            estimators: out.estimators,
        }
    }
}

/// Splits consecutive records into messages of at most
/// [`MAX_TICKS_PER_MESSAGE`], also breaking wherever the sequence has a
/// gap so one message always covers consecutive ticks only.
pub fn batches(records: &[TelemetryRecord]) -> impl Iterator<Item = &[TelemetryRecord]> {
    let mut rest = records;
    std::iter::from_fn(move || {
        if rest.is_empty() {
            return None;
        }
        let mut n = 1;
        while n < rest.len()
            && n < MAX_TICKS_PER_MESSAGE
            && rest[n].seq == rest[n - 1].seq.wrapping_add(1)
        {
            n += 1;
        }
        let (head, tail) = rest.split_at(n);
        rest = tail;
        Some(head)
    })
}

/// Decimation for a client that asked for `rate` records per second: it
/// gets every `every`-th tick, chosen by the tick's grid index so all
/// clients at one rate see the same ticks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Decimator {
    every: u64,
}

impl Decimator {
    /// Full rate: every tick.
    pub const FULL: Self = Self { every: 1 };

    /// The decimator for `rate_hz` at the loop's `period_s`: every
    /// ⌈(1/period)/rate⌉-th tick; a rate at or above the loop's is full
    /// rate. `None` for a rate that is not finite and > 0.
    #[must_use]
    pub fn for_rate(rate_hz: f64, period_s: f64) -> Option<Self> {
        if !(rate_hz.is_finite() && rate_hz > 0.0 && period_s > 0.0) {
            return None;
        }
        let every = (1.0 / (period_s * rate_hz)).ceil().max(1.0);
        Some(Self {
            every: every.min(1e9) as u64,
        })
    }

    /// Keep every n-th tick.
    #[must_use]
    pub fn every(&self) -> u64 {
        self.every
    }

    /// Whether the tick with grid index `seq` is kept.
    #[must_use]
    pub fn keeps(&self, seq: u64) -> bool {
        seq.is_multiple_of(self.every)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(seq: u64) -> TelemetryRecord {
        TelemetryRecord {
            seq,
            ..TelemetryRecord::default()
        }
    }

    #[test]
    fn batches_are_consecutive_and_bounded() {
        let seqs: Vec<u64> = (0..25).chain(30..33).collect();
        let records: Vec<_> = seqs.iter().map(|s| rec(*s)).collect();
        let sizes: Vec<usize> = batches(&records).map(<[_]>::len).collect();
        assert_eq!(sizes, vec![10, 10, 5, 3]);
        for b in batches(&records) {
            for w in b.windows(2) {
                assert_eq!(w[1].seq, w[0].seq + 1);
            }
        }
        assert_eq!(batches(&[]).count(), 0);
    }

    #[test]
    fn decimation() {
        assert_eq!(Decimator::for_rate(500.0, 0.002), Some(Decimator::FULL));
        assert_eq!(Decimator::for_rate(1000.0, 0.002), Some(Decimator::FULL));
        let d = Decimator::for_rate(50.0, 0.002).expect("valid");
        assert_eq!(d.every(), 10);
        assert!(d.keeps(0) && d.keeps(10) && !d.keeps(5));
        assert_eq!(Decimator::for_rate(60.0, 0.002).map(|d| d.every()), Some(9));
        assert_eq!(Decimator::for_rate(0.0, 0.002), None);
        assert_eq!(Decimator::for_rate(f64::NAN, 0.002), None);
    }

    #[test]
    fn wire_names() {
        let json = serde_json::to_value(rec(3)).expect("ser");
        for key in [
            "t",
            "dt",
            "v",
            "u_h",
            "f",
            "f_m",
            "W",
            "dW_dfm",
            "F_v",
            "zeta",
            "power",
            "energy",
            "pose",
            "detached",
            "barrier_violated",
            "control",
            "robot_link",
            "sensor_link",
            "fault",
        ] {
            assert!(json.get(key).is_some(), "missing {key}");
        }
        assert_eq!(json["fault"], serde_json::Value::Null);
        assert_eq!(json["control"], "idle");
        assert_eq!(json["robot_link"], "ok");
    }
}
