//! The pre-flight against a running go1 server's own links: the robot
//! and sensor cannot be opened a second time (the robot serves one client,
//! the port one reader), so the live run reads the links' counters before
//! and after a window while the loop keeps sending what it sends (the
//! stand command while stopped), records the raw pressures the reader
//! thread parses for the bias, reloads the calibration file `serve`
//! loaded, and takes the loop's statistics since start.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use tandem_core::loop_stats::LoopStatsSnapshot;
use tandem_core::preflight::{
    HostMeasurement, Measurements, RobotMeasurement, SENSOR_WINDOW_S, SensorMeasurement,
    VacuumExpectation,
};
use tandem_core::protocol::state::RealtimeReport;

use crate::backend::go1_status::{CrcReport, HardwareReport, HardwareStatus};
use crate::links::pressure_recorder::{PressureRecorder, Recording};

/// What the live run reads.
#[derive(Debug, Clone)]
pub struct LiveLinks {
    /// The links' counters, as `GET /api/state` shows them.
    pub status: Arc<HardwareStatus>,
    /// The raw pressures the reader thread parses.
    pub recorder: Arc<PressureRecorder>,
    /// The calibration file `serve` loaded (`None`: the authors' constants).
    pub calibration: Option<PathBuf>,
    /// The rate the cup should send, Hz.
    pub sensor_hz: f64,
    /// The stand command's mode byte.
    pub stand_mode: u8,
    /// The `levelFlag` the loop sends.
    pub level_flag: u8,
}

/// The host's figures from the loop's statistics.
#[must_use]
pub fn host_of(
    stats: &LoopStatsSnapshot,
    period_us: f64,
    seconds: f64,
    realtime: &RealtimeReport,
) -> HostMeasurement {
    HostMeasurement {
        seconds,
        ticks: stats.ticks,
        period_us,
        lateness_p99_us: stats.lateness.p99_us,
        lateness_max_us: stats.lateness.max_us,
        period_max_us: stats.period_max_us,
        overruns: stats.overruns,
        fifo_priority: realtime.fifo_priority,
        memory_locked: realtime.memory_locked,
        clock: "CLOCK_MONOTONIC, absolute deadlines".to_owned(),
    }
}

/// Measures for [`SENSOR_WINDOW_S`] and returns every figure but the
/// host's, which `host` gives once the window is over.
pub async fn measure(links: &LiveLinks, host: impl FnOnce() -> HostMeasurement) -> Measurements {
    let window = Duration::from_secs_f64(SENSOR_WINDOW_S);
    let (cal, calibration) = super::calibration::load(links.calibration.as_deref());
    let before = links.status.report();
    // Busy with a calibration recording: the counters still count, only
    // the bias is not measured.
    let recording = links.recorder.start().is_ok();
    tokio::time::sleep(window).await;
    let after = links.status.report();
    let rec = if recording {
        links.recorder.finish()
    } else {
        Recording::default()
    };
    let robot = robot_of(&before, &after, links, window.as_secs_f64());
    let mut sensor = SensorMeasurement {
        port: if after.sensor.health.connected {
            Ok(after.sensor.path.display().to_string())
        } else {
            Err(format!("{} is not connected", after.sensor.path.display()))
        },
        window_s: window.as_secs_f64(),
        expected_hz: links.sensor_hz,
        vacuum_expected: VacuumExpectation::Any,
        ..SensorMeasurement::default()
    };
    super::sensor::fill(
        &mut sensor,
        &(before.sensor.health, before.sensor.plausibility),
        &(after.sensor.health, after.sensor.plausibility),
        &rec,
        &cal,
    );
    Measurements {
        robot,
        sensor,
        calibration,
        host: host(),
    }
}

fn robot_of(
    before: &HardwareReport,
    after: &HardwareReport,
    links: &LiveLinks,
    window_s: f64,
) -> RobotMeasurement {
    let (b, a) = (&before.robot.health, &after.robot.health);
    let d = |x: u64, y: u64| y.saturating_sub(x);
    RobotMeasurement {
        addr: after.robot.addr.to_string(),
        window_s,
        sent: d(b.sent, a.sent),
        received: d(b.received, a.received),
        good: d(b.good, a.good),
        crc_errors: d(b.crc_errors, a.crc_errors),
        malformed: d(b.bad_length + b.bad_head, a.bad_length + a.bad_head),
        repeated: d(b.repeated, a.repeated),
        foreign: d(b.foreign, a.foreign),
        crc_form: after.robot.crc_form.map(|f| {
            match f {
                CrcReport::Plain => "plain",
                CrcReport::Encrypted => "encrypted",
            }
            .to_owned()
        }),
        mode: after.robot.mode.filter(|_| d(b.good, a.good) > 0),
        battery_percent: after.robot.battery_percent,
        commanded_mode: links.stand_mode,
        level_flag: links.level_flag,
    }
}
