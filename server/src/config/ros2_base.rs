//! `[ros2_base]`: settings of `--backend ros2`, a ROS 2 mobile base as the
//! robot and the MIGHTY cup over serial (every key optional, unknown keys
//! refused). The DDS domain is `[ros2] domain` (the lab's ROS_DOMAIN_ID);
//! the topics are ROS 2 names, checked by ROS 2's rules. The sensor keys
//! mean what they mean under `[go1]`.

use std::path::PathBuf;

use serde::Deserialize;
use tandem_core::mighty::plausibility::PlausibilityConfig;
use tandem_core::ros2::names::dds_topic;

use super::go1::{DEFAULT_ROBOT_TIMEOUT_MS, DEFAULT_SENSOR_TIMEOUT_MS};
use super::{ConfigError, invalid};

/// The command topic by default: what base drivers subscribe to.
pub const DEFAULT_CMD_VEL: &str = "/cmd_vel";
/// The odometry topic by default.
pub const DEFAULT_ODOM: &str = "/odom";

/// `[ros2_base]` as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ros2BaseSection {
    /// The base's command topic (`geometry_msgs/msg/Twist`; default `/cmd_vel`).
    pub cmd_vel: Option<String>,
    /// The base's odometry topic (`nav_msgs/msg/Odometry`; default `/odom`).
    pub odom: Option<String>,
    /// The MIGHTY serial port (default: the first /dev/ttyACM*).
    pub sensor: Option<PathBuf>,
    /// Calibration JSON (default: the authors' constants).
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode (default false).
    pub shadow: Option<bool>,
    /// No fresh odometry for this long while running → stop (ms).
    pub robot_timeout_ms: Option<u64>,
    /// No sensor sample for this long while running → stop (ms).
    pub sensor_timeout_ms: Option<u64>,
    /// `[ros2_base.plausibility]`: the sensor's plausibility gate.
    pub plausibility: PlausibilityConfig,
}

/// The validated settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2BaseSettings {
    /// The command topic, a ROS 2 name.
    pub cmd_vel: String,
    /// The odometry topic, a ROS 2 name.
    pub odom: String,
    /// Serial port; `None` auto-detects.
    pub sensor: Option<PathBuf>,
    /// Calibration file.
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode.
    pub shadow: bool,
    /// Odometry timeout (s).
    pub robot_timeout_s: f64,
    /// Sensor timeout (s).
    pub sensor_timeout_s: f64,
    /// The sensor's plausibility gate.
    pub plausibility: PlausibilityConfig,
}

// ms counts far below 2^52
fn ms_to_s(ms: u64) -> f64 {
    ms as f64 / 1000.0
}

impl Default for Ros2BaseSettings {
    fn default() -> Self {
        Self {
            cmd_vel: DEFAULT_CMD_VEL.to_owned(),
            odom: DEFAULT_ODOM.to_owned(),
            sensor: None,
            calibration: None,
            shadow: false,
            robot_timeout_s: ms_to_s(DEFAULT_ROBOT_TIMEOUT_MS),
            sensor_timeout_s: ms_to_s(DEFAULT_SENSOR_TIMEOUT_MS),
            plausibility: PlausibilityConfig::default(),
        }
    }
}

impl Ros2BaseSettings {
    /// The topics' DDS names (`rt/…`), by ROS 2's rules (flags laid over).
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming `ros2_base.cmd_vel` or `.odom`.
    pub fn dds_topics(&self) -> Result<(String, String), ConfigError> {
        let topic = |key: &str, name: &str| {
            if !name.starts_with('/') {
                return Err(invalid(key, "must be an absolute ROS 2 name (`/cmd_vel`)"));
            }
            dds_topic("/", name).map_err(|e| invalid(key, e.rule))
        };
        let cmd_vel = topic("ros2_base.cmd_vel", &self.cmd_vel)?;
        let odom = topic("ros2_base.odom", &self.odom)?;
        if cmd_vel == odom {
            return Err(invalid(
                "ros2_base.odom",
                "must differ from ros2_base.cmd_vel",
            ));
        }
        Ok((cmd_vel, odom))
    }
}

impl Ros2BaseSection {
    /// Checks every rule and builds the settings.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `ros2_base.` key.
    pub fn validate(&self) -> Result<Ros2BaseSettings, ConfigError> {
        let d = Ros2BaseSettings::default();
        let robot_timeout_ms = self.robot_timeout_ms.unwrap_or(DEFAULT_ROBOT_TIMEOUT_MS);
        if !(10..=5_000).contains(&robot_timeout_ms) {
            return Err(invalid(
                "ros2_base.robot_timeout_ms",
                "must be within 10..=5000",
            ));
        }
        let sensor_timeout_ms = self.sensor_timeout_ms.unwrap_or(DEFAULT_SENSOR_TIMEOUT_MS);
        if !(10..=5_000).contains(&sensor_timeout_ms) {
            return Err(invalid(
                "ros2_base.sensor_timeout_ms",
                "must be within 10..=5000",
            ));
        }
        self.plausibility
            .validate()
            .map_err(|e| invalid(format!("ros2_base.plausibility.{}", e.field), e.rule))?;
        let s = Ros2BaseSettings {
            cmd_vel: self.cmd_vel.clone().unwrap_or(d.cmd_vel),
            odom: self.odom.clone().unwrap_or(d.odom),
            sensor: self.sensor.clone(),
            calibration: self.calibration.clone(),
            shadow: self.shadow.unwrap_or(false),
            robot_timeout_s: ms_to_s(robot_timeout_ms),
            sensor_timeout_s: ms_to_s(sensor_timeout_ms),
            plausibility: self.plausibility,
        };
        s.dds_topics()?;
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_follow_ros2s_rules() {
        let d = Ros2BaseSection::default().validate().expect("defaults");
        assert_eq!(
            d.dds_topics().expect("topics"),
            ("rt/cmd_vel".to_owned(), "rt/odom".to_owned())
        );
        let s: Ros2BaseSection =
            toml::from_str("cmd_vel = \"/base/cmd_vel\"\nodom = \"/base/odom\"").expect("toml");
        let v = s.validate().expect("valid");
        assert_eq!(v.dds_topics().expect("topics").0, "rt/base/cmd_vel");
        for (text, key) in [
            ("cmd_vel = \"cmd_vel\"", "ros2_base.cmd_vel"),
            ("odom = \"/odom//x\"", "ros2_base.odom"),
            ("odom = \"/cmd_vel\"", "ros2_base.odom"),
            ("robot_timeout_ms = 0", "ros2_base.robot_timeout_ms"),
        ] {
            let e = toml::from_str::<Ros2BaseSection>(text)
                .expect("toml")
                .validate()
                .expect_err(text)
                .to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
        assert!(toml::from_str::<Ros2BaseSection>("topic = \"/x\"").is_err());
    }
}
