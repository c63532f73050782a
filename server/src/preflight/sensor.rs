//! The sensor over its window: the real [`MightyLink`] opened as `serve`
//! opens it (framer, parser, calibration, plausibility gate on its reader
//! thread), its counters read before and after, and its raw pressures
//! recorded for the bias check.

use std::time::Duration;

use tandem_core::mighty::{Calibration, Pressures};
use tandem_core::preflight::{SensorMeasurement, VacuumExpectation};

use crate::links::mighty_serial::{MightyLink, SerialConfig};
use crate::links::pressure_recorder::Recording;
use crate::links::sensor_gate::PlausibilityReport;
use crate::links::serial_health::SerialHealth;

/// What the sensor is expected to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorExpectation {
    /// Lines per second the cup should send.
    pub rate_hz: f64,
    /// The vacuum, if asserted.
    pub vacuum: VacuumExpectation,
}

/// Opens the port, reads for `window`, and reports; the link (and its
/// reader thread) is closed on return.
#[must_use]
pub fn measure(
    config: &SerialConfig,
    window: Duration,
    expect: SensorExpectation,
) -> SensorMeasurement {
    let mut m = SensorMeasurement {
        expected_hz: expect.rate_hz,
        vacuum_expected: expect.vacuum,
        dead_zone: config.calibration.dead_zone,
        window_s: window.as_secs_f64(),
        ..SensorMeasurement::default()
    };
    let link = match MightyLink::open(config) {
        Ok(link) => link,
        Err(e) => {
            m.port = Err(e.to_string());
            return m;
        }
    };
    m.port = Ok(link.path().display().to_string());
    let recorder = link.recorder();
    let before = (link.health(), link.gate_board().report());
    // A fresh link has no recording running; if one were, the figures
    // would still be counted, only the bias would be missing.
    let recording = recorder.start().is_ok();
    std::thread::sleep(window);
    let after = (link.health(), link.gate_board().report());
    let rec = if recording {
        recorder.finish()
    } else {
        Recording::default()
    };
    drop(link);
    fill(&mut m, &before, &after, &rec, &config.calibration);
    m
}

/// The window's counter deltas and the recorded pressures' means, into `m`
/// (also the live server's path, with its own snapshots).
pub fn fill(
    m: &mut SensorMeasurement,
    before: &(SerialHealth, PlausibilityReport),
    after: &(SerialHealth, PlausibilityReport),
    rec: &Recording,
    cal: &Calibration,
) {
    let (h0, g0) = before;
    let (h1, g1) = after;
    m.lines_ok = h1.lines_ok.saturating_sub(h0.lines_ok);
    m.lines_bad = (h1.malformed + h1.overlong).saturating_sub(h0.malformed + h0.overlong);
    m.rejected = g1.rejected.saturating_sub(g0.rejected);
    m.halts = g1.halts.saturating_sub(g0.halts);
    m.last_rejection = g1
        .last
        .filter(|_| m.rejected > 0)
        .map(|r| format!("{} {}", r.reason.as_str(), r.field.as_str()));
    m.dead_zone = cal.dead_zone;
    let samples: Vec<&Pressures> = rec.samples.iter().map(|(_, p)| p).collect();
    if samples.is_empty() {
        return;
    }
    #[allow(clippy::cast_precision_loss)] // far below 2^52 samples
    let n = samples.len() as f64;
    let mut sum = [0.0; 4];
    let mut vacuum = 0.0;
    let mut lost = 0usize;
    for p in &samples {
        for (s, r) in sum.iter_mut().zip(cal.residuals(p)) {
            *s += r;
        }
        vacuum += p.vacuum;
        lost += usize::from(cal.vacuum_lost(p));
    }
    m.mean_residuals = Some(sum.map(|s| s / n));
    m.mean_vacuum = Some(vacuum / n);
    m.vacuum_lost = Some(2 * lost > samples.len());
}
