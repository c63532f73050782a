//! The pre-flight against a running robot server's own links (go1 or
//! go2): the robot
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
    Go2RobotMeasurement, HostMeasurement, Measurements, RobotLinkMeasurement, RobotMeasurement,
    SENSOR_WINDOW_S, SensorMeasurement, VacuumExpectation,
};
use tandem_core::protocol::state::RealtimeReport;

use crate::backend::go1_status::{CrcReport, HardwareReport, HardwareStatus, SensorLinkReport};
use crate::backend::go2_status::{Go2HardwareReport, Go2Status};
use crate::links::pressure_recorder::{PressureRecorder, Recording};

/// The robot link the live run reads, by robot.
#[derive(Debug, Clone)]
pub enum LiveRobot {
    /// The Go1's counters (and what its stand command carries).
    Go1 {
        /// The links' counters, as `GET /api/state` shows them.
        status: Arc<HardwareStatus>,
        /// The stand command's mode byte.
        stand_mode: u8,
        /// The `levelFlag` the loop sends.
        level_flag: u8,
    },
    /// The Go2's counters.
    Go2 {
        /// The links' counters, as `GET /api/state` shows them.
        status: Arc<Go2Status>,
    },
}

/// What the live run reads.
#[derive(Debug, Clone)]
pub struct LiveLinks {
    /// The robot link.
    pub robot: LiveRobot,
    /// The raw pressures the reader thread parses.
    pub recorder: Arc<PressureRecorder>,
    /// The calibration file `serve` loaded (`None`: the authors' constants).
    pub calibration: Option<PathBuf>,
    /// The rate the cup should send, Hz.
    pub sensor_hz: f64,
}

/// One snapshot of the links.
enum Snapshot {
    Go1(HardwareReport),
    Go2(Go2HardwareReport),
}

impl Snapshot {
    fn of(robot: &LiveRobot) -> Self {
        match robot {
            LiveRobot::Go1 { status, .. } => Self::Go1(status.report()),
            LiveRobot::Go2 { status } => Self::Go2(status.report()),
        }
    }

    fn sensor(&self) -> &SensorLinkReport {
        match self {
            Self::Go1(r) => &r.sensor,
            Self::Go2(r) => &r.sensor,
        }
    }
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
    let before = Snapshot::of(&links.robot);
    // Busy with a calibration recording: the counters still count, only
    // the bias is not measured.
    let recording = links.recorder.start().is_ok();
    tokio::time::sleep(window).await;
    let after = Snapshot::of(&links.robot);
    let rec = if recording {
        links.recorder.finish()
    } else {
        Recording::default()
    };
    let window_s = window.as_secs_f64();
    let robot = match (&before, &after, &links.robot) {
        (
            Snapshot::Go1(b),
            Snapshot::Go1(a),
            LiveRobot::Go1 {
                stand_mode,
                level_flag,
                ..
            },
        ) => RobotLinkMeasurement::Go1(robot_of(b, a, (*stand_mode, *level_flag), window_s)),
        (Snapshot::Go2(b), Snapshot::Go2(a), _) => {
            RobotLinkMeasurement::Go2(go2_robot_of(b, a, window_s))
        }
        _ => RobotLinkMeasurement::default(),
    };
    let (before, after) = (before.sensor(), after.sensor());
    let mut sensor = SensorMeasurement {
        port: if after.health.connected {
            Ok(after.path.display().to_string())
        } else {
            Err(format!("{} is not connected", after.path.display()))
        },
        window_s: window.as_secs_f64(),
        expected_hz: links.sensor_hz,
        vacuum_expected: VacuumExpectation::Any,
        ..SensorMeasurement::default()
    };
    super::sensor::fill(
        &mut sensor,
        &(before.health, before.plausibility.clone()),
        &(after.health, after.plausibility.clone()),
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

fn go2_robot_of(
    before: &Go2HardwareReport,
    after: &Go2HardwareReport,
    window_s: f64,
) -> Go2RobotMeasurement {
    let (b, a) = (&before.go2, &after.go2);
    let d = |x: u64, y: u64| y.saturating_sub(x);
    let states = d(b.health.states, a.health.states);
    let fresh = states > 0;
    Go2RobotMeasurement {
        network: match &a.interface {
            Some(i) => format!("DDS domain {} on {i}", a.domain),
            None => format!("DDS domain {}", a.domain),
        },
        window_s,
        states,
        foreign: d(b.health.foreign, a.health.foreign),
        repeated: d(b.health.repeated, a.health.repeated),
        api_version_ok: a.health.api_version_ok,
        reply_errors: d(b.health.reply_errors, a.health.reply_errors),
        last_reply_code: a.health.last_reply_code,
        error_code: a.error_code.filter(|_| fresh),
        mode: a.mode.filter(|_| fresh),
        standing: fresh && a.standing,
    }
}

fn robot_of(
    before: &HardwareReport,
    after: &HardwareReport,
    (stand_mode, level_flag): (u8, u8),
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
        commanded_mode: stand_mode,
        level_flag,
    }
}
