//! The sensor's checks (DESIGN §4, §8): the port opens, lines arrive at
//! the configured rate, parse, pass the plausibility gate; the calibration
//! loads and agrees with a reading at rest; the vacuum is as expected.
//!
//! The bias check (`sensor_bias`) holds each chamber's bias-free reading
//! r_i = p_i − (a_i p_v + b_i), averaged over the window, against the
//! others: at rest every r_i is 0, and an object resting on the cup or an
//! even pull adds the same to all four, so the spread r_i − mean(r) must
//! stay within the calibration's dead-zone (the band it declares as zero;
//! the calibration file does not carry its fit's residual). A swapped or
//! miswired chamber shows as two chambers off in opposite directions, by
//! the difference of their biases at this p_v; chambers whose biases are
//! closer than the dead-zone (with the authors' constants at p_v = 300,
//! every pair but P1↔P4) are invisible at rest, which is why the sign check under load
//! exists.

use super::{fail, fraction, pass, skipped, verdict};
use crate::protocol::preflight::PreflightCheck;

/// How long the sensor is read, s.
pub const SENSOR_WINDOW_S: f64 = 3.0;
/// The line rate may differ from the configured one by this share.
pub const SENSOR_RATE_TOLERANCE: f64 = 0.2;
/// Largest share of lines that do not parse (malformed or overlong).
pub const PARSE_ERROR_LIMIT: f64 = 0.01;
/// Largest share of parsed samples the plausibility gate rejects.
pub const REJECT_LIMIT: f64 = 0.01;

/// What the operator expects of the vacuum (`--vacuum`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VacuumExpectation {
    /// Not asserted: the check reports what it saw.
    #[default]
    Any,
    /// The object is on the cup.
    Present,
    /// Nothing on the cup.
    Absent,
}

/// What the sensor link saw over its window.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorMeasurement {
    /// The port, or why it did not open.
    pub port: Result<String, String>,
    /// The window, s.
    pub window_s: f64,
    /// The rate the cup should send, Hz.
    pub expected_hz: f64,
    /// Lines that parsed.
    pub lines_ok: u64,
    /// Lines that did not (malformed or overlong).
    pub lines_bad: u64,
    /// Parsed samples the gate rejected.
    pub rejected: u64,
    /// Halts for a run of rejected samples.
    pub halts: u64,
    /// The gate's last reason and field, as text (`range p3`).
    pub last_rejection: Option<String>,
    /// Mean bias-free reading per chamber P1…P4 over the accepted samples
    /// (pressure units); `None` when there were none.
    pub mean_residuals: Option<[f64; 4]>,
    /// Mean p_v over the accepted samples.
    pub mean_vacuum: Option<f64>,
    /// The vacuum read as lost in most accepted samples.
    pub vacuum_lost: Option<bool>,
    /// The calibration's dead-zone (pressure units).
    pub dead_zone: f64,
    /// What the operator expects of the vacuum.
    pub vacuum_expected: VacuumExpectation,
}

impl Default for SensorMeasurement {
    /// Nothing measured: the port did not open.
    fn default() -> Self {
        Self {
            port: Err("not opened".to_owned()),
            window_s: 0.0,
            expected_hz: 10.0,
            lines_ok: 0,
            lines_bad: 0,
            rejected: 0,
            halts: 0,
            last_rejection: None,
            mean_residuals: None,
            mean_vacuum: None,
            vacuum_lost: None,
            dead_zone: 5.0,
            vacuum_expected: VacuumExpectation::Any,
        }
    }
}

/// The calibration file: where it came from and whether it loaded.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationMeasurement {
    /// The file, or "the authors' constants".
    pub source: String,
    /// Loaded and valid, or the loader's words (they name the field).
    pub loaded: Result<(), String>,
}

impl Default for CalibrationMeasurement {
    fn default() -> Self {
        Self {
            source: "the authors' constants".to_owned(),
            loaded: Ok(()),
        }
    }
}

fn vacuum_limit(e: VacuumExpectation) -> String {
    match e {
        VacuumExpectation::Any => "reported (give --vacuum present|absent to assert)".to_owned(),
        VacuumExpectation::Present => "present (object on the cup)".to_owned(),
        VacuumExpectation::Absent => "absent (nothing on the cup)".to_owned(),
    }
}

fn rate_limit(m: &SensorMeasurement) -> String {
    format!(
        "{:.1} Hz ± {:.0} % over {SENSOR_WINDOW_S:.0} s",
        m.expected_hz,
        SENSOR_RATE_TOLERANCE * 100.0
    )
}

fn parse_limit() -> String {
    format!("≤ {:.0} % malformed lines", PARSE_ERROR_LIMIT * 100.0)
}

fn plausible_limit() -> String {
    format!("≤ {:.0} % rejected, no halt", REJECT_LIMIT * 100.0)
}

fn bias_limit(dead_zone: f64) -> String {
    format!("every chamber within ±{dead_zone:.1} of the others' mean (the dead-zone)")
}

/// The sensor's and the calibration's checks, in order.
pub(super) fn checks(m: &SensorMeasurement, cal: &CalibrationMeasurement) -> Vec<PreflightCheck> {
    let mut out = Vec::with_capacity(7);
    let port = match &m.port {
        Ok(path) => {
            out.push(pass(
                "sensor_port",
                format!("{path} open"),
                "opens".to_owned(),
            ));
            true
        }
        Err(why) => {
            out.push(fail(
                "sensor_port",
                why.clone(),
                "opens".to_owned(),
                "plug the cup in, give --sensor PATH, and check the user may open it (group dialout)".to_owned(),
            ));
            false
        }
    };
    if port {
        rate_and_lines(m, &mut out);
    } else {
        out.push(skipped("sensor_rate", rate_limit(m), "sensor_port"));
        out.push(skipped("sensor_parse", parse_limit(), "sensor_port"));
        out.push(skipped(
            "sensor_plausible",
            plausible_limit(),
            "sensor_port",
        ));
    }
    out.push(match &cal.loaded {
        Ok(()) => pass(
            "calibration",
            format!("{} loaded", cal.source),
            "loads and is valid".to_owned(),
        ),
        Err(why) => fail(
            "calibration",
            why.clone(),
            "loads and is valid".to_owned(),
            "give the file `serve` uses (--calibration, or [go1] calibration), or make one with `tandem calibrate`".to_owned(),
        ),
    });
    out.push(bias(m, cal, port));
    out.push(vacuum(m, port));
    out
}

fn rate_and_lines(m: &SensorMeasurement, out: &mut Vec<PreflightCheck>) {
    let lines = m.lines_ok + m.lines_bad;
    #[allow(clippy::cast_precision_loss)] // counts far below 2^52
    let rate_hz = if m.window_s > 0.0 {
        lines as f64 / m.window_s
    } else {
        0.0
    };
    let off = if m.expected_hz > 0.0 {
        (rate_hz - m.expected_hz).abs() / m.expected_hz
    } else {
        f64::INFINITY
    };
    let rate_hint = if lines == 0 {
        "no lines: the cup is stalled, asleep, or another program reads the port".to_owned()
    } else {
        "the cup streams at another rate than configured: check its firmware's rate, or give --sensor-hz the rate it is meant to send".to_owned()
    };
    out.push(verdict(
        "sensor_rate",
        off <= SENSOR_RATE_TOLERANCE,
        format!("{rate_hz:.2} Hz ({lines} lines in {:.1} s)", m.window_s),
        rate_limit(m),
        rate_hint,
    ));
    if lines == 0 {
        out.push(skipped("sensor_parse", parse_limit(), "sensor_rate"));
        out.push(skipped(
            "sensor_plausible",
            plausible_limit(),
            "sensor_rate",
        ));
        return;
    }
    let bad = fraction(m.lines_bad, lines);
    out.push(verdict(
        "sensor_parse",
        bad <= PARSE_ERROR_LIMIT,
        format!("{} of {lines} lines malformed", m.lines_bad),
        parse_limit(),
        "lines do not read as p3,p4,p5,p1,p2: a wrong baud rate, a wrong device, or another firmware".to_owned(),
    ));
    if m.lines_ok == 0 {
        out.push(skipped(
            "sensor_plausible",
            plausible_limit(),
            "sensor_parse",
        ));
        return;
    }
    let rejected = fraction(m.rejected, m.lines_ok);
    let last = m
        .last_rejection
        .as_deref()
        .map_or_else(String::new, |r| format!(", last {r}"));
    out.push(verdict(
        "sensor_plausible",
        rejected <= REJECT_LIMIT && m.halts == 0,
        format!(
            "{} of {} rejected, {} halts{last}",
            m.rejected, m.lines_ok, m.halts
        ),
        plausible_limit(),
        "the gate rejects the cup's readings: a pressure out of range or jumping (a leak, a loose tube), or limits in [go1.plausibility] that do not fit this cup".to_owned(),
    ));
}

fn bias(m: &SensorMeasurement, cal: &CalibrationMeasurement, port: bool) -> PreflightCheck {
    let limit = bias_limit(m.dead_zone);
    if cal.loaded.is_err() {
        return skipped("sensor_bias", limit, "calibration");
    }
    if !port {
        return skipped("sensor_bias", limit, "sensor_port");
    }
    let Some(r) = m.mean_residuals else {
        return skipped("sensor_bias", limit, "sensor_plausible");
    };
    let mean = r.iter().sum::<f64>() / 4.0;
    let spread = r.map(|x| x - mean);
    let worst = (0..4)
        .max_by(|&a, &b| spread[a].abs().total_cmp(&spread[b].abs()))
        .unwrap_or(0);
    let value = format!(
        "r − mean = [{:+.1}, {:+.1}, {:+.1}, {:+.1}] (P1…P4), worst P{}",
        spread[0],
        spread[1],
        spread[2],
        spread[3],
        worst + 1
    );
    let off: Vec<String> = (0..4)
        .filter(|&i| spread[i].abs() > m.dead_zone)
        .map(|i| format!("P{}", i + 1))
        .collect();
    verdict(
        "sensor_bias",
        off.is_empty(),
        value,
        limit,
        format!(
            "with nobody touching the object, {} read off the others: two chambers swapped or miswired (check the order p3,p4,p5,p1,p2), a calibration from another cup, or a hand on the object; recalibrate at rest with `tandem calibrate`",
            off.join(" and ")
        ),
    )
}

fn vacuum(m: &SensorMeasurement, port: bool) -> PreflightCheck {
    let limit = vacuum_limit(m.vacuum_expected);
    if !port {
        return skipped("vacuum", limit, "sensor_port");
    }
    let Some(lost) = m.vacuum_lost else {
        return skipped("vacuum", limit, "sensor_plausible");
    };
    let pv = m.mean_vacuum.unwrap_or(f64::NAN);
    let seen = if lost { "absent" } else { "present" };
    let ok = match m.vacuum_expected {
        VacuumExpectation::Any => true,
        VacuumExpectation::Present => !lost,
        VacuumExpectation::Absent => lost,
    };
    verdict(
        "vacuum",
        ok,
        format!("{seen} (p_v {pv:.0})"),
        limit,
        if lost {
            "no vacuum: attach the object, check the pump and the tube".to_owned()
        } else {
            "the cup holds a vacuum: take the object off for a no-load check".to_owned()
        },
    )
}
