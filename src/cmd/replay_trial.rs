//! `tandem replay --trial DIR/NAME`: a live trial replayed tick for tick
//! ([`tandem_core::trial::replay`]). Without parameter flags it writes the
//! trial's CSV again and says whether every cell equals the recording's;
//! with `--params`, `--bap` or `--damping` it is a what-if and prints one
//! JSON object comparing the recorded and replayed outcomes: closed loop
//! for a sim trial whose file keeps its world's start
//! ([`tandem_core::trial::closed_loop`]), open loop otherwise.

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;
use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;
use tandem_core::trial::closed_loop::{SimStart, replay_closed_loop};
use tandem_core::trial::log::{
    TrialLog, TrialLogWriter, format_line, read_trial_log, without_measured,
};
use tandem_core::trial::record::TrialRecord;
use tandem_core::trial::replay::{OutcomeAccumulator, WhatIf, replay_trial};

use super::controller_args::{ControllerArgs, OnOff};

/// `DIR/NAME` → `DIR/NAME.csv`, `DIR/NAME.trial.json` (a path given with
/// either extension works too).
fn trial_paths(trial: &Path) -> (PathBuf, PathBuf) {
    let text = trial.to_string_lossy();
    let stem = text
        .strip_suffix(".trial.json")
        .or_else(|| text.strip_suffix(".csv"))
        .unwrap_or(&text)
        .to_owned();
    (
        PathBuf::from(format!("{stem}.csv")),
        PathBuf::from(format!("{stem}.trial.json")),
    )
}

fn read_trial(trial: &Path) -> anyhow::Result<(TrialRecord, TrialLog, PathBuf)> {
    let (csv, json) = trial_paths(trial);
    let text =
        std::fs::read_to_string(&json).with_context(|| format!("reading {}", json.display()))?;
    let record: TrialRecord =
        serde_json::from_str(&text).with_context(|| format!("trial file {}", json.display()))?;
    let file = File::open(&csv).with_context(|| format!("opening {}", csv.display()))?;
    let log = read_trial_log(BufReader::new(file)).with_context(|| format!("{}", csv.display()))?;
    Ok((record, log, csv))
}

/// The what-if's change to every recorded parameter set, or `None` when
/// no flag asks for one. A parameter file is a patch: only its keys
/// change.
fn what_if(args: &ControllerArgs) -> anyhow::Result<Option<impl Fn(Params) -> Params>> {
    if args.params.is_none() && args.bap.is_none() && args.damping.is_none() {
        return Ok(None);
    }
    let patch = match &args.params {
        Some(path) => Some(
            std::fs::read_to_string(path)
                .with_context(|| format!("reading parameter file {}", path.display()))?,
        ),
        None => None,
    };
    if let Some(text) = &patch {
        Params::default()
            .patched_from_json(text)
            .with_context(|| "parameter file".to_owned())?;
    }
    let (bap, damping) = (args.bap, args.damping);
    Ok(Some(move |p: Params| {
        let mut p = patch
            .as_deref()
            .and_then(|text| p.patched_from_json(text).ok())
            .unwrap_or(p);
        if let Some(b) = bap {
            p.bap = b == OnOff::On;
        }
        if let Some(d) = damping {
            p.damping_mode = d.into();
        }
        p
    }))
}

/// Runs `tandem replay --trial`.
///
/// # Errors
/// Unreadable or unreplayable trial files, invalid parameters, an
/// unwritable output.
pub fn run(trial: &Path, output: Option<&Path>, args: &ControllerArgs) -> anyhow::Result<()> {
    let (record, log, csv) = read_trial(trial)?;
    if let Some(change) = what_if(args)? {
        return print_what_if(&record, &log, &change);
    }
    let output = output.context("`--output OUT.csv` is required (a what-if needs none)")?;
    let mut rows: Vec<TelemetryRecord> = Vec::with_capacity(log.rows.len());
    replay_trial(&record, &log, None, |r| rows.push(*r)).context("replay")?;
    let out = File::create(output).with_context(|| format!("creating {}", output.display()))?;
    // In the recording's own columns (a log from before the measured ones
    // is written as it was).
    let mut writer = TrialLogWriter::like(
        BufWriter::new(out),
        record.first_seq,
        record.period_ns,
        &log,
    )?;
    for r in &rows {
        writer.write(r)?;
    }
    writer
        .into_inner()
        .with_context(|| format!("writing {}", output.display()))?
        .flush()?;
    let replayed = std::fs::read_to_string(output)?;
    let differing = replayed
        .lines()
        .skip(1)
        .zip(&log.lines)
        .enumerate()
        .filter(|(_, (a, b))| a != b)
        .map(|(k, _)| k + 1)
        .collect::<Vec<_>>();
    match differing.first() {
        None => eprintln!(
            "replayed {} ticks of {} into {}: every cell equals the recording's",
            rows.len(),
            csv.display(),
            output.display()
        ),
        // A script that trusts the exit status must be told.
        Some(first) => anyhow::bail!(
            "replayed {} ticks of {} into {}: {} rows differ from the recording, the first at data row {first}",
            rows.len(),
            csv.display(),
            output.display(),
            differing.len()
        ),
    }
    Ok(())
}

fn print_what_if(
    record: &TrialRecord,
    log: &TrialLog,
    change: &dyn Fn(Params) -> Params,
) -> anyhow::Result<()> {
    let mut recorded = OutcomeAccumulator::new(record.period_ns);
    let mut exact: Vec<TelemetryRecord> = Vec::with_capacity(log.rows.len());
    replay_trial(record, log, None, |r| {
        recorded.push(r);
        exact.push(*r);
    })
    .context("replaying the recording")?;
    let sim_start: Option<SimStart> = record
        .sim_start
        .clone()
        .map(serde_json::from_value)
        .transpose()
        .context("the trial file's `sim_start`")?;
    let mut replayed = OutcomeAccumulator::new(record.period_ns);
    let (mut dv_xy, mut dw, mut k) = (0.0_f64, 0.0_f64, 0);
    let mut compare = |r: &TelemetryRecord| {
        replayed.push(r);
        if let Some(e) = exact.get(k) {
            dv_xy = dv_xy.max((r.v[0] - e.v[0]).hypot(r.v[1] - e.v[1]));
            dw = dw.max((r.v[2] - e.v[2]).abs());
        }
        k += 1;
    };
    let mut reproduces = None;
    match &sim_start {
        Some(start) => {
            // First the unchanged closed loop against the recording: the
            // what-if is only as good as this.
            let (mut same, mut line, mut row) = (true, String::new(), 0);
            replay_closed_loop(record, log, start, None, |r| {
                format_line(&mut line, r, record.first_seq, record.period_ns);
                let shown = if log.measured {
                    line.trim_end()
                } else {
                    without_measured(line.trim_end())
                };
                same &= log.lines.get(row).is_some_and(|l| l == shown);
                row += 1;
            })
            .context("the closed-loop replay")?;
            reproduces = Some(same && row == log.lines.len());
            replay_closed_loop(record, log, start, Some(change), &mut compare)
                .context("the what-if")?;
        }
        None => {
            replay_trial(record, log, Some(change), &mut compare).context("the what-if")?;
        }
    }
    let report = WhatIf {
        recorded: recorded.finish(),
        replayed: replayed.finish(),
        max_v_difference_xy: dv_xy,
        max_omega_difference: dw,
        open_loop: sim_start.is_none(),
        closed_loop: sim_start.is_some(),
        closed_loop_reproduces_recording: reproduces,
    };
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}
