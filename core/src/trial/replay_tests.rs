use super::*;
use crate::control::{EstopPress, EstopSource, LinkStatus, SupervisorConfig, SupervisorSnapshot};
use crate::mighty::plausibility::{RejectReason, Rejection, SampleField, Verdict};
use crate::protocol::trial::TrialLabels;
use crate::trial::log::{TrialLogWriter, read_trial_log};
use crate::trial::record::{Software, TRIAL_FORMAT, TRIAL_VERSION, TimedCommand, TrialLoopStats};

const PERIOD_NS: u64 = 2_000_000;

/// A stand-in for the live loop: the supervisor, commands before ticks,
/// records out, as server::control::thread does it.
struct Loop {
    sup: Supervisor,
    seq: u64,
    params_seq: u64,
    cmd_seq: u64,
    commands: Vec<TimedCommand>,
    records: Vec<TelemetryRecord>,
}

impl Loop {
    fn new() -> Self {
        Self {
            sup: Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid"),
            seq: 0,
            params_seq: 0,
            cmd_seq: 0,
            commands: Vec::new(),
            records: Vec::new(),
        }
    }

    fn request(&mut self, request: ControlRequest) {
        self.cmd_seq += 1;
        if self.sup.request(request).is_ok() {
            self.commands.push(TimedCommand {
                seq: self.seq,
                cmd_seq: self.cmd_seq,
                command: AppliedCommand::Request { request },
            });
        }
    }

    fn params(&mut self, params: Params) {
        self.cmd_seq += 1;
        self.sup.set_params(params).expect("valid");
        self.params_seq = self.cmd_seq;
        self.commands.push(TimedCommand {
            seq: self.seq,
            cmd_seq: self.cmd_seq,
            command: AppliedCommand::Params { params },
        });
    }

    /// One tick after `skipped` skipped periods with this input.
    fn tick(&mut self, skipped: u64, mut input: SupervisorInput) {
        self.seq += skipped;
        input.skipped_periods = skipped;
        let out = self.sup.tick(&input);
        let record = TelemetryRecord::new(
            &out,
            self.sup.params(),
            &RecordContext {
                seq: self.seq,
                period_s: PERIOD_NS as f64 * 1e-9,
                sensor_link: input.sensor_link,
                robot_link: input.robot_link,
                sample_fresh: !self.seq.is_multiple_of(3),
                cmd_seq: self.cmd_seq,
                estop: self.sup.latest_estop(),
                params_seq: self.params_seq,
                verdict: input.verdict_in_effect(),
                skipped,
                cup_detached: input.detached,
                ..RecordContext::default()
            },
        );
        self.records.push(record);
        self.seq += 1;
    }
}

fn pull(k: u64) -> SupervisorInput {
    let phase = k as f64 * 0.013;
    let fx = 25.0 * phase.sin();
    SupervisorInput {
        u_h: [fx, 4.0 * phase.cos(), 1.5 * (2.0 * phase).sin()],
        f: [-fx / 4.0 - 6.0, -5.0, -4.0 + phase.cos(), -7.0],
        dt_s: 0.002,
        ..SupervisorInput::default()
    }
}

/// A trial with every kind of tick: skipped periods with capped and
/// uncapped dt, mid-trial parameter sets and toggles, a rejected and a
/// non-finite sample, a stale link, the stop ramp, an e-stop and its
/// reset, a second start, a detachment.
fn eventful_trial() -> (TrialRecord, Vec<TelemetryRecord>) {
    let mut l = Loop::new();
    for k in 0..50 {
        l.tick(0, pull(k));
    }
    let params = l.sup.params().to_owned();
    let first_seq = l.seq;
    let initial = l.sup.snapshot();
    let params_seq = l.params_seq;
    l.request(ControlRequest::Start);
    for k in 0..3000u64 {
        let mut input = pull(k);
        match k {
            400 => l.params(Params {
                k1: params.k1 * 1.5,
                ..params
            }),
            700 => l.params(Params {
                bap: false,
                ..*l.sup.params()
            }),
            900 => {
                input.sensor_verdict = Verdict::Rejected(Rejection {
                    reason: RejectReason::Jump,
                    field: SampleField::F1,
                });
            }
            901 => input.u_h[1] = f64::NAN,
            1000 => l.params(Params {
                damping_mode: crate::params::DampingMode::High,
                bap: true,
                ..*l.sup.params()
            }),
            1200 => input.sensor_link = LinkStatus::Stale,
            1201 | 1700 => l.request(ControlRequest::Start),
            1500 => l.request(ControlRequest::Stop),
            1800 => l.request(ControlRequest::Estop(EstopPress {
                seq: 1,
                source: EstopSource::Rest,
            })),
            1900 => l.request(ControlRequest::Reset { estop: Some(1) }),
            1901 => l.request(ControlRequest::Start),
            2500.. => input.detached = k >= 2600,
            _ => {}
        }
        let skipped = match k {
            300 => 1,
            600 => 49, // 100 ms late: dt capped at the loop's limit
            _ => 0,
        };
        if skipped > 0 {
            input.dt_s = (skipped + 1) as f64 * 0.002;
            if skipped > 10 {
                input.dt_s = 0.02;
            }
        }
        l.tick(skipped, input);
    }
    let trial = TrialRecord {
        format: TRIAL_FORMAT.to_owned(),
        version: TRIAL_VERSION,
        name: "trial-test".to_owned(),
        shadow: false,
        kind: crate::trial::record::TrialKind::Admittance,
        labels: TrialLabels::default(),
        backend: "sim".to_owned(),
        software: Software::default(),
        started_utc: "2026-12-16T00:00:00Z".to_owned(),
        period_ns: PERIOD_NS,
        first_seq,
        params,
        params_seq,
        supervisor: SupervisorConfig::default(),
        initial,
        commands: l.commands.clone(),
        events: Vec::new(),
        scenario: None,
        sim_start: None,
        calibration: None,
        loop_stats: TrialLoopStats::default(),
        metrics: None,
        complete: true,
        recording_failed: None,
    };
    let records = l.records.split_off(50);
    (trial, records)
}

fn csv_of(records: &[TelemetryRecord], first_seq: u64) -> String {
    let mut bytes = Vec::new();
    let mut w = TrialLogWriter::new(&mut bytes, first_seq, PERIOD_NS).expect("header");
    for r in records {
        w.write(r).expect("row");
    }
    drop(w);
    String::from_utf8(bytes).expect("utf8")
}

#[test]
fn a_manual_drive_is_on_file_but_not_replayed() {
    let (mut trial, records) = eventful_trial();
    trial.kind = crate::trial::record::TrialKind::Manual;
    let text = csv_of(&records, trial.first_seq);
    let log = read_trial_log(text.as_bytes()).expect("read");
    let e = replay_trial(&trial, &log, None, |_| {}).expect_err("manual");
    assert!(e.to_string().contains("manual"), "{e}");
    // An older trial file without `kind` is a trial of the controller.
    let mut json = serde_json::to_value(&trial).expect("json");
    json.as_object_mut().expect("object").remove("kind");
    let old: crate::trial::record::TrialRecord = serde_json::from_value(json).expect("reads");
    assert_eq!(old.kind, crate::trial::record::TrialKind::Admittance);
}

#[test]
fn a_replayed_trial_reproduces_every_cell() {
    let (trial, records) = eventful_trial();
    let text = csv_of(&records, trial.first_seq);
    // The trial has what it should: every mode of a trial (manual drive
    // is no trial's) and a detachment.
    for mode in ControlMode::ALL
        .into_iter()
        .filter(|m| *m != ControlMode::Manual)
    {
        assert!(records.iter().any(|r| r.control == mode), "{mode:?}");
    }
    assert!(records.iter().any(|r| r.skipped == 49));
    let log = read_trial_log(text.as_bytes()).expect("read");
    let mut replayed = Vec::new();
    let n = replay_trial(&trial, &log, None, |r| replayed.push(*r)).expect("replay");
    assert_eq!(n as usize, records.len());
    let again = csv_of(&replayed, trial.first_seq);
    for (k, (a, b)) in text.lines().zip(again.lines()).enumerate() {
        assert_eq!(a, b, "line {k}");
    }
    assert_eq!(text, again);
}

#[test]
fn the_trial_file_round_trips_through_json_exactly() {
    let (trial, _) = eventful_trial();
    let json = serde_json::to_string(&trial).expect("ser");
    let back: TrialRecord = serde_json::from_str(&json).expect("de");
    assert_eq!(back, trial);
}

#[test]
fn a_replay_from_a_wrong_start_differs() {
    let (mut trial, records) = eventful_trial();
    let text = csv_of(&records, trial.first_seq);
    let log = read_trial_log(text.as_bytes()).expect("read");
    trial.initial = SupervisorSnapshot {
        controller: crate::admittance::ControllerState {
            energy_j: trial.initial.controller.energy_j + 1e-9,
            ..trial.initial.controller
        },
        ..trial.initial
    };
    let mut replayed = Vec::new();
    replay_trial(&trial, &log, None, |r| replayed.push(*r)).expect("replay");
    assert_ne!(csv_of(&replayed, trial.first_seq), text);
}

#[test]
fn a_what_if_changes_the_outcome_and_says_it_is_open_loop() {
    let (trial, records) = eventful_trial();
    let text = csv_of(&records, trial.first_seq);
    let log = read_trial_log(text.as_bytes()).expect("read");
    let softer = |p: Params| Params {
        damping_xy: p.damping_xy * 0.5,
        ..p
    };
    let mut recorded = OutcomeAccumulator::new(PERIOD_NS);
    for r in &records {
        recorded.push(r);
    }
    let mut replayed = OutcomeAccumulator::new(PERIOD_NS);
    replay_trial(&trial, &log, Some(&softer), |r| replayed.push(r)).expect("what-if");
    let (a, b) = (recorded.finish(), replayed.finish());
    assert_ne!(a.energy_j, b.energy_j);
    assert!(a.detached && b.detached, "the cup's signal is an input");
    assert_eq!(a.detached_at_s, b.detached_at_s);
}

#[test]
fn a_file_with_lost_records_is_refused() {
    let (mut trial, records) = eventful_trial();
    let log = read_trial_log(csv_of(&records, trial.first_seq).as_bytes()).expect("read");
    trial.loop_stats.records_lost = 2;
    let e = replay_trial(&trial, &log, None, |_| {}).expect_err("refused");
    assert!(e.to_string().contains("`loop.records_lost` = 2"), "{e}");
}
