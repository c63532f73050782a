//! The pre-flight's judging (`tandem doctor`, `GET /api/preflight`):
//! measurements of the robot link, the sensor, the calibration and the
//! host's loop in, one [`PreflightReport`] out, each check with its value,
//! its limit and, when it fails, what to do. Pure: the server measures
//! (`tandem_server::preflight`) and hands the figures here, so the CLI and
//! the live server judge alike and the rules are tested without hardware.
//!
//! A check that cannot be measured because an earlier one failed is
//! `skipped`, naming that check: the table shows one cause, not its echoes.
//!
//! ```
//! use tandem_core::preflight::{judge, Measurements};
//! let report = judge(&Measurements::default());
//! assert!(!report.ok); // nothing measured: the robot link fails first
//! assert_eq!(report.first_failed.as_deref(), Some("robot_link"));
//! ```

mod go2_robot;
mod host;
mod robot;
mod sensor;
pub mod sign_check;

pub use go2_robot::{GO2_RATE_MIN_HZ, Go2RobotMeasurement};
pub use host::{HostMeasurement, LOOP_MAX_LIMIT_US, LOOP_P99_LIMIT_US};
pub use robot::{
    CRC_ERROR_LIMIT, ROBOT_BATTERY_MIN_PERCENT, ROBOT_RATE_MIN_HZ, ROBOT_WINDOW_S, RobotMeasurement,
};
pub use sensor::{
    CalibrationMeasurement, PARSE_ERROR_LIMIT, REJECT_LIMIT, SENSOR_RATE_TOLERANCE,
    SENSOR_WINDOW_S, SensorMeasurement, VacuumExpectation,
};

use crate::protocol::preflight::{CheckStatus, PreflightCheck, PreflightReport};

/// The check names with the go1 backend, in the order they run (the
/// JSON's `name`s). With the go2 backend the robot's five are
/// `robot_link`, `robot_rate`, `robot_service`, `robot_state`,
/// `robot_mode`.
pub const CHECK_NAMES: [&str; 13] = [
    "robot_link",
    "robot_crc",
    "robot_rate",
    "robot_state",
    "robot_mode",
    "sensor_port",
    "sensor_rate",
    "sensor_parse",
    "sensor_plausible",
    "calibration",
    "sensor_bias",
    "vacuum",
    "loop",
];

/// Everything one pre-flight measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Measurements {
    /// The robot link over its window.
    pub robot: RobotLinkMeasurement,
    /// The MIGHTY link over its window.
    pub sensor: SensorMeasurement,
    /// The calibration file.
    pub calibration: CalibrationMeasurement,
    /// The host's control loop.
    pub host: HostMeasurement,
}

/// What the robot link measured, by robot.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotLinkMeasurement {
    /// The Go1 over UDP.
    Go1(RobotMeasurement),
    /// The Go2 over DDS.
    Go2(Go2RobotMeasurement),
}

impl Default for RobotLinkMeasurement {
    fn default() -> Self {
        Self::Go1(RobotMeasurement::default())
    }
}

/// Judges every check, in order.
#[must_use]
pub fn judge(m: &Measurements) -> PreflightReport {
    let mut checks = match &m.robot {
        RobotLinkMeasurement::Go1(r) => robot::checks(r),
        RobotLinkMeasurement::Go2(r) => go2_robot::checks(r),
    };
    checks.extend(sensor::checks(&m.sensor, &m.calibration));
    checks.push(host::check(&m.host));
    PreflightReport::of(checks)
}

/// A passed check.
fn pass(name: &str, value: String, limit: String) -> PreflightCheck {
    PreflightCheck {
        name: name.to_owned(),
        value,
        limit,
        ok: true,
        status: CheckStatus::Pass,
        hint: String::new(),
    }
}

/// A failed check with what to do.
fn fail(name: &str, value: String, limit: String, hint: String) -> PreflightCheck {
    PreflightCheck {
        name: name.to_owned(),
        value,
        limit,
        ok: false,
        status: CheckStatus::Fail,
        hint,
    }
}

/// `pass` or `fail` as `ok` says.
fn verdict(name: &str, ok: bool, value: String, limit: String, hint: String) -> PreflightCheck {
    if ok {
        pass(name, value, limit)
    } else {
        fail(name, value, limit, hint)
    }
}

/// A check not measured because `cause` failed.
fn skipped(name: &str, limit: String, cause: &str) -> PreflightCheck {
    PreflightCheck {
        name: name.to_owned(),
        value: "not measured".to_owned(),
        limit,
        ok: false,
        status: CheckStatus::Skipped,
        hint: format!("fix `{cause}` first"),
    }
}

/// `part` of `whole` as a fraction (0 when there is no whole).
#[allow(clippy::cast_precision_loss)] // counts far below 2^52
fn fraction(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
    }
}

#[cfg(test)]
mod tests;
