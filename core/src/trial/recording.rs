//! What a recording of the live loop is made of, without the files: cutting
//! the telemetry stream into trials (every start … stop of the loop), the
//! log row of a record, and the events of a trial (parameter changes and
//! toggles announced by the API).

use serde::Serialize;

use crate::admittance::TickOutput;
use crate::control::ControlMode;
use crate::logs::format::LogRow;
use crate::params::{PARAM_NAMES, Params};
use crate::telemetry::TelemetryRecord;

/// Longest (s) a trial stays open after the loop left `running` while the
/// command ramps down; after that it closes even if the ramp has not ended.
pub const RAMP_GRACE_S: f64 = 5.0;

/// What one record means for the trial in progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialStep {
    /// Not in a trial: nothing to record.
    Outside,
    /// A trial begins with this record.
    Begin,
    /// A record inside the trial.
    Inside,
    /// The trial's last record.
    End,
}

/// Cuts the stream into trials: a trial begins with the first `running`
/// (or `manual`: a manual drive is recorded the same way) record
/// and ends once the loop has left that mode and the command is zero (the
/// stop ramp recorded too), or [`RAMP_GRACE_S`] after it left.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TrialCutter {
    open: bool,
    left_running_at_s: Option<f64>,
    /// The moving mode the open trial began in.
    began_in: ControlMode,
}

impl TrialCutter {
    /// Classifies the next record.
    pub fn push(&mut self, r: &TelemetryRecord) -> TrialStep {
        let running = matches!(r.control, ControlMode::Running | ControlMode::Manual);
        if !self.open {
            if running {
                self.open = true;
                self.left_running_at_s = None;
                self.began_in = r.control;
                return TrialStep::Begin;
            }
            return TrialStep::Outside;
        }
        if running && r.control != self.began_in {
            // Manual drive asked for while a trial's stop still ramped (or
            // the other way round): that trial ends here, the next record
            // begins the other.
            self.open = false;
            return TrialStep::End;
        }
        if running {
            self.left_running_at_s = None;
            return TrialStep::Inside;
        }
        let left = *self.left_running_at_s.get_or_insert(r.t);
        if r.v.iter().all(|v| *v == 0.0) || r.t - left >= RAMP_GRACE_S {
            self.open = false;
            return TrialStep::End;
        }
        TrialStep::Inside
    }

    /// A trial is open.
    #[must_use]
    pub fn is_open(&self) -> bool {
        self.open
    }
}

/// The log row (DESIGN §6) of a record, time measured from the trial's
/// first record `t0_s`.
#[must_use]
pub fn log_row(r: &TelemetryRecord, t0_s: f64) -> LogRow {
    LogRow {
        time_s: r.t - t0_s,
        tick: TickOutput {
            v: r.v,
            u_h: r.u_h,
            u: [r.u_h[0], r.u_h[1], r.u_h[2] + r.f_v],
            power_w: r.power,
            zeta: r.zeta,
            f: r.f,
            f_m: r.f_m,
            w: r.w,
            dw_dfm: r.dw_dfm,
            f_v: r.f_v,
            energy_j: r.energy,
            pose: r.pose,
            barrier_violated: r.barrier_violated,
            f_hat: r.f_hat,
            f_hat_m: r.f_hat_m,
            input_rejected: false,
            dt_s: r.dt,
        },
        detached: r.detached,
    }
}

/// One event of a trial: a parameter change or toggle, an operator
/// request the loop applied (start, stop, reset, e-stop), a mode change, a
/// fault raised, the detachment. Flat and typed throughout (every property
/// one JSON type), so every MCAP tool can show `/events`.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct TrialEvent {
    /// Grid index of the tick it belongs to: a command or parameter set
    /// the loop applied before that tick, or what that tick reported.
    pub seq: u64,
    /// Trial time (s) of that tick, an exact grid time.
    pub t: f64,
    /// `param`, `start`, `stop`, `reset`, `estop`, `mode`, `fault`,
    /// `detached` or `preflight_override` (a failed pre-flight check the
    /// operator went on without: every trial opens with one per override).
    pub kind: String,
    /// The parameter's name (DESIGN §6) for `param`, the e-stop's source
    /// for `estop`, the check for `preflight_override`; empty otherwise.
    pub field: String,
    /// The value before, as text (`0.5`, `true`, `variable`, `idle`);
    /// empty where there is none.
    pub from: String,
    /// The value after, as text; for `fault` the fault, for `estop` the
    /// press's number, for `preflight_override` the operator's reason.
    pub to: String,
}

impl TrialEvent {
    /// An event of `kind` at tick `seq`, trial time `t`.
    #[must_use]
    pub fn new(seq: u64, t: f64, kind: &str) -> Self {
        Self {
            seq,
            t,
            kind: kind.to_owned(),
            field: String::new(),
            from: String::new(),
            to: String::new(),
        }
    }
}

/// A fault's wire name (`sensor_stale`, …), empty for none.
#[must_use]
pub fn fault_text(f: Option<crate::control::Fault>) -> String {
    f.and_then(|f| serde_json::to_value(f).ok())
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

/// A request the loop applied, as an event of tick `seq` at trial time
/// `t`: an e-stop names its source (`field`) and number (`to`), a reset
/// the e-stop it cleared (`to`). The recorder and the live Foxglove
/// `/events` both use it.
#[must_use]
pub fn request_event(seq: u64, t: f64, request: crate::control::ControlRequest) -> TrialEvent {
    use crate::control::ControlRequest;
    let mut e = TrialEvent::new(seq, t, request.name());
    match request {
        ControlRequest::Estop(press) => {
            e.field = press.source.as_str().to_owned();
            e.to = press.seq.to_string();
        }
        ControlRequest::Reset { estop: Some(n) } => e.to = n.to_string(),
        _ => {}
    }
    e
}

/// What record `r` reports against the one before, `prev`, as events of
/// its tick at trial time `t`: a mode change, a new fault, the
/// detachment. The recorder and the live Foxglove `/events` both use it.
pub fn record_events(
    prev: &TelemetryRecord,
    r: &TelemetryRecord,
    t: f64,
    out: &mut Vec<TrialEvent>,
) {
    if r.control != prev.control {
        let mut e = TrialEvent::new(r.seq, t, "mode");
        e.from = prev.control.as_str().to_owned();
        e.to = r.control.as_str().to_owned();
        out.push(e);
    }
    if r.fault.is_some() && r.fault != prev.fault {
        let mut e = TrialEvent::new(r.seq, t, "fault");
        e.from = fault_text(prev.fault);
        e.to = fault_text(r.fault);
        out.push(e);
    }
    if r.detached && !prev.detached {
        out.push(TrialEvent::new(r.seq, t, "detached"));
    }
}

/// A JSON value as an event's text: strings bare, others as JSON.
fn value_text(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The parameters that differ between `old` and `new`, as events of the
/// tick `seq` at trial time `t`.
#[must_use]
pub fn param_changes(old: &Params, new: &Params, seq: u64, t: f64) -> Vec<TrialEvent> {
    let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) =
        (serde_json::to_value(old), serde_json::to_value(new))
    else {
        return Vec::new();
    };
    PARAM_NAMES
        .iter()
        .filter_map(|name| {
            let (from, to) = (a.get(*name)?, b.get(*name)?);
            (from != to).then(|| TrialEvent {
                field: (*name).to_owned(),
                from: value_text(from),
                to: value_text(to),
                ..TrialEvent::new(seq, t, "param")
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::DampingMode;

    fn rec(t: f64, control: ControlMode, vx: f64) -> TelemetryRecord {
        TelemetryRecord {
            t,
            control,
            v: [vx, 0.0, 0.0],
            ..TelemetryRecord::default()
        }
    }

    #[test]
    fn a_manual_drive_is_a_trial_of_its_own() {
        use crate::trial::record::TrialKind;
        let mut c = TrialCutter::default();
        let records = [
            rec(0.000, ControlMode::Manual, 0.0),
            rec(0.002, ControlMode::Manual, 0.1),
            rec(0.004, ControlMode::Idle, 0.05),
            rec(0.006, ControlMode::Idle, 0.0),
            rec(0.008, ControlMode::Running, 0.0),
            rec(0.010, ControlMode::Idle, 0.02),
            // Manual asked for while the trial's stop still ramps.
            rec(0.012, ControlMode::Manual, 0.01),
            rec(0.014, ControlMode::Manual, 0.02),
        ];
        let steps: Vec<TrialStep> = records.iter().map(|r| c.push(r)).collect();
        use TrialStep::{Begin, End, Inside};
        assert_eq!(
            steps,
            [Begin, Inside, Inside, End, Begin, Inside, End, Begin]
        );
        assert_eq!(TrialKind::of(records[0].control), TrialKind::Manual);
        assert_eq!(TrialKind::of(records[4].control), TrialKind::Admittance);
    }

    #[test]
    fn a_trial_spans_start_to_the_end_of_the_stop_ramp() {
        let mut c = TrialCutter::default();
        let steps: Vec<TrialStep> = [
            rec(0.000, ControlMode::Idle, 0.0),
            rec(0.002, ControlMode::Running, 0.0),
            rec(0.004, ControlMode::Running, 0.3),
            rec(0.006, ControlMode::Idle, 0.2),
            rec(0.008, ControlMode::Idle, 0.0),
            rec(0.010, ControlMode::Idle, 0.0),
            rec(0.012, ControlMode::Running, 0.1),
            rec(0.014, ControlMode::Estopped, 0.0),
        ]
        .iter()
        .map(|r| c.push(r))
        .collect();
        use TrialStep::*;
        assert_eq!(
            steps,
            vec![Outside, Begin, Inside, Inside, End, Outside, Begin, End]
        );
    }

    #[test]
    fn a_ramp_that_never_ends_closes_after_the_grace() {
        let mut c = TrialCutter::default();
        assert_eq!(
            c.push(&rec(0.0, ControlMode::Running, 1.0)),
            TrialStep::Begin
        );
        assert_eq!(c.push(&rec(1.0, ControlMode::Idle, 1.0)), TrialStep::Inside);
        assert_eq!(c.push(&rec(5.9, ControlMode::Idle, 1.0)), TrialStep::Inside);
        assert_eq!(c.push(&rec(6.0, ControlMode::Idle, 1.0)), TrialStep::End);
        assert!(!c.is_open());
    }

    #[test]
    fn log_row_carries_the_record_and_rebases_time() {
        let r = TelemetryRecord {
            t: 10.5,
            f_v: 2.0,
            u_h: [1.0, 0.0, 0.5],
            dt: 0.002,
            ..rec(10.5, ControlMode::Running, 0.2)
        };
        let row = log_row(&r, 10.0);
        assert_eq!(row.time_s, 0.5);
        assert_eq!(row.tick.u, [1.0, 0.0, 2.5]);
        assert_eq!(row.tick.v, [0.2, 0.0, 0.0]);
        assert_eq!(row.tick.dt_s, 0.002);
    }

    #[test]
    fn param_changes_name_each_changed_field() {
        let old = Params::default();
        let new = Params {
            k2: 3.0,
            bap: false,
            damping_mode: DampingMode::High,
            ..old
        };
        let ev = param_changes(&old, &new, 7, 1.25);
        let fields: Vec<&str> = ev.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(fields, vec!["k2", "bap", "damping_mode"]);
        assert_eq!((ev[1].from.as_str(), ev[1].to.as_str()), ("true", "false"));
        assert_eq!(ev[2].to, "high");
        assert!(
            ev.iter()
                .all(|e| e.seq == 7 && e.t == 1.25 && e.kind == "param")
        );
        assert!(param_changes(&old, &old, 0, 0.0).is_empty());
    }
}
