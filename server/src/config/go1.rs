//! `[go1]`: settings of the Go1 + MIGHTY backend (every key optional,
//! unknown keys refused), with `[go1.plausibility]`, the sensor's
//! plausibility gate (DESIGN §8), validated into [`Go1Settings`];
//! `tandem serve` flags override them.

use std::net::SocketAddr;
use std::path::PathBuf;

use serde::Deserialize;
use tandem_core::mighty::plausibility::PlausibilityConfig;

use super::{ConfigError, invalid};
use crate::links::go1_udp::{DEFAULT_LOCAL_PORT, DEFAULT_ROBOT_ADDR, StandCommand};

/// `[go1]` as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Go1Section {
    /// The robot's address (default 192.168.123.161:8082).
    pub robot: Option<String>,
    /// Local UDP port (default 8090; 0 picks one).
    pub local_port: Option<u16>,
    /// `levelFlag` byte (default 238 = 0xEE; some non-EDU dogs want 0).
    pub level_flag: Option<u8>,
    /// What a stop sends: `idle` (mode 0, default) or `zero_walk` (mode 2, v = 0).
    pub stand: Option<StandCommand>,
    /// The MIGHTY serial port (default: the first /dev/ttyACM*).
    pub sensor: Option<PathBuf>,
    /// Calibration JSON (default: the authors' constants).
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode (default false): the controller runs, the
    /// robot is sent only the stand command until the operator leaves it.
    pub shadow: Option<bool>,
    /// No good HighState for this long while running → stop (ms).
    pub robot_timeout_ms: Option<u64>,
    /// No sensor sample for this long while running → stop (ms).
    pub sensor_timeout_ms: Option<u64>,
    /// `[go1.plausibility]`: the sensor's plausibility gate (DESIGN §8,
    /// docs/hardware.md); every key optional.
    pub plausibility: PlausibilityConfig,
}

/// The validated settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Go1Settings {
    /// The robot.
    pub robot_addr: SocketAddr,
    /// Local UDP port.
    pub local_port: u16,
    /// `levelFlag`.
    pub level_flag: u8,
    /// The stop command.
    pub stand: StandCommand,
    /// Serial port; `None` auto-detects.
    pub sensor: Option<PathBuf>,
    /// Calibration file; `None` uses the authors' constants.
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode (docs/hardware.md); the sim backend takes it
    /// too (its simulated robot then stands).
    pub shadow: bool,
    /// HighState timeout (s).
    pub robot_timeout_s: f64,
    /// Sensor timeout (s).
    pub sensor_timeout_s: f64,
    /// The sensor's plausibility gate.
    pub plausibility: PlausibilityConfig,
}

/// DESIGN §5: no HighState for 100 ms → stop.
pub const DEFAULT_ROBOT_TIMEOUT_MS: u64 = 100;
/// DESIGN §8: no sample for 300 ms (three periods at the paper's 10 Hz) → stop.
pub const DEFAULT_SENSOR_TIMEOUT_MS: u64 = 300;

impl Default for Go1Settings {
    fn default() -> Self {
        Self {
            robot_addr: DEFAULT_ROBOT_ADDR,
            local_port: DEFAULT_LOCAL_PORT,
            level_flag: tandem_core::go1::HIGH_LEVEL_FLAG,
            stand: StandCommand::Idle,
            sensor: None,
            calibration: None,
            shadow: false,
            robot_timeout_s: ms_to_s(DEFAULT_ROBOT_TIMEOUT_MS),
            sensor_timeout_s: ms_to_s(DEFAULT_SENSOR_TIMEOUT_MS),
            plausibility: PlausibilityConfig::default(),
        }
    }
}

// ms counts far below 2^52
fn ms_to_s(ms: u64) -> f64 {
    ms as f64 / 1000.0
}

impl Go1Section {
    /// Checks every rule and builds the settings.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `go1.` key.
    pub fn validate(&self) -> Result<Go1Settings, ConfigError> {
        let d = Go1Settings::default();
        let robot_addr = match &self.robot {
            Some(text) => text
                .parse()
                .map_err(|_| invalid("go1.robot", "must be an IP address and port"))?,
            None => d.robot_addr,
        };
        let robot_timeout_ms = self.robot_timeout_ms.unwrap_or(DEFAULT_ROBOT_TIMEOUT_MS);
        if !(10..=5_000).contains(&robot_timeout_ms) {
            return Err(invalid("go1.robot_timeout_ms", "must be within 10..=5000"));
        }
        let sensor_timeout_ms = self.sensor_timeout_ms.unwrap_or(DEFAULT_SENSOR_TIMEOUT_MS);
        if !(10..=5_000).contains(&sensor_timeout_ms) {
            return Err(invalid("go1.sensor_timeout_ms", "must be within 10..=5000"));
        }
        self.plausibility
            .validate()
            .map_err(|e| invalid(format!("go1.plausibility.{}", e.field), e.rule))?;
        Ok(Go1Settings {
            robot_addr,
            local_port: self.local_port.unwrap_or(d.local_port),
            level_flag: self.level_flag.unwrap_or(d.level_flag),
            stand: self.stand.unwrap_or(d.stand),
            sensor: self.sensor.clone(),
            calibration: self.calibration.clone(),
            shadow: self.shadow.unwrap_or(d.shadow),
            robot_timeout_s: ms_to_s(robot_timeout_ms),
            sensor_timeout_s: ms_to_s(sensor_timeout_ms),
            plausibility: self.plausibility,
        })
    }
}

/// Parses a `levelFlag` given as decimal (`238`) or hex (`0xEE`).
///
/// # Errors
/// A message naming the rule.
pub fn parse_level_flag(text: &str) -> Result<u8, String> {
    let t = text.trim();
    let parsed = match t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        Some(hex) => u8::from_str_radix(hex, 16),
        None => t.parse(),
    };
    parsed.map_err(|_| format!("`{text}`: must be a byte, decimal (238) or hex (0xEE)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_overrides() {
        let d = Go1Section::default().validate().expect("defaults");
        assert_eq!(d, Go1Settings::default());
        assert_eq!(d.robot_addr.to_string(), "192.168.123.161:8082");
        let s: Go1Section = toml::from_str(
            "robot = \"127.0.0.1:9000\"\nlevel_flag = 0\nstand = \"zero_walk\"\nsensor_timeout_ms = 500\nshadow = true",
        )
        .expect("toml");
        let v = s.validate().expect("valid");
        assert_eq!(v.robot_addr.port(), 9000);
        assert_eq!(v.level_flag, 0);
        assert_eq!(v.stand, StandCommand::ZeroWalk);
        assert!(v.shadow && !d.shadow, "shadow is off unless asked for");
        assert!((v.sensor_timeout_s - 0.5).abs() < 1e-12);
    }

    #[test]
    fn rules_name_the_key() {
        let s = Go1Section {
            robot: Some("robot".into()),
            ..Go1Section::default()
        };
        assert!(
            s.validate()
                .expect_err("bad")
                .to_string()
                .contains("go1.robot")
        );
        let s = Go1Section {
            robot_timeout_ms: Some(0),
            ..Go1Section::default()
        };
        let e = s.validate().expect_err("bad").to_string();
        assert!(e.contains("go1.robot_timeout_ms"), "{e}");
        assert!(toml::from_str::<Go1Section>("speed = 1").is_err());
    }

    #[test]
    fn plausibility_limits_from_the_table() {
        let s: Go1Section =
            toml::from_str("[plausibility]\nforce_jump_n = 4.0\nhalt_after_rejections = 5")
                .expect("toml");
        let v = s.validate().expect("valid");
        assert!((v.plausibility.force_jump_n - 4.0).abs() < 1e-12);
        assert_eq!(v.plausibility.halt_after_rejections, 5);
        assert!(
            (v.plausibility.vacuum_jump - PlausibilityConfig::default().vacuum_jump).abs() < 1e-12
        );
        let s: Go1Section = toml::from_str("[plausibility]\ntorque_jump_nm = -1.0").expect("toml");
        let e = s.validate().expect_err("bad").to_string();
        assert!(e.contains("go1.plausibility.torque_jump_nm"), "{e}");
        assert!(toml::from_str::<Go1Section>("[plausibility]\njump = 1.0").is_err());
    }

    #[test]
    fn level_flags() {
        assert_eq!(parse_level_flag("0xEE"), Ok(0xEE));
        assert_eq!(parse_level_flag("238"), Ok(238));
        assert_eq!(parse_level_flag("0"), Ok(0));
        assert!(parse_level_flag("0x1FF").is_err());
        assert!(parse_level_flag("high").is_err());
    }
}
