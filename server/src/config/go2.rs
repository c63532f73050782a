//! `[go2]`: settings of the Go2 (DDS) + MIGHTY backend (every key
//! optional, unknown keys refused), validated into [`Go2Settings`];
//! `tandem serve` flags override them. The sensor keys mean what they
//! mean under `[go1]`.

use std::net::IpAddr;
use std::path::PathBuf;

use serde::Deserialize;
use tandem_core::mighty::plausibility::PlausibilityConfig;

use super::go1::{DEFAULT_ROBOT_TIMEOUT_MS, DEFAULT_SENSOR_TIMEOUT_MS};
use super::{ConfigError, invalid};

/// The largest DDS domain id (RTPS's port mapping: 0..=232).
pub const MAX_DOMAIN: u16 = 232;

/// `[go2]` as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Go2Section {
    /// The network interface on the robot's network: a name (`eth0`) or
    /// its local address; default every interface.
    pub interface: Option<String>,
    /// The DDS domain (default 0, the Go2's).
    pub domain: Option<u16>,
    /// The MIGHTY serial port (default: the first /dev/ttyACM*).
    pub sensor: Option<PathBuf>,
    /// Calibration JSON (default: the authors' constants).
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode (default false).
    pub shadow: Option<bool>,
    /// No fresh state for this long while running → stop (ms).
    pub robot_timeout_ms: Option<u64>,
    /// No sensor sample for this long while running → stop (ms).
    pub sensor_timeout_ms: Option<u64>,
    /// `[go2.plausibility]`: the sensor's plausibility gate.
    pub plausibility: PlausibilityConfig,
}

/// The validated settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Go2Settings {
    /// The interface as given (name or address), `None`: every one.
    pub interface: Option<String>,
    /// The DDS domain.
    pub domain: u16,
    /// Serial port; `None` auto-detects.
    pub sensor: Option<PathBuf>,
    /// Calibration file; `None` uses the authors' constants.
    pub calibration: Option<PathBuf>,
    /// Start in shadow mode.
    pub shadow: bool,
    /// State timeout (s).
    pub robot_timeout_s: f64,
    /// Sensor timeout (s).
    pub sensor_timeout_s: f64,
    /// The sensor's plausibility gate.
    pub plausibility: PlausibilityConfig,
}

impl Default for Go2Settings {
    fn default() -> Self {
        Self {
            interface: None,
            domain: 0,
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

/// The local address DDS binds for `interface`: an address as given, or
/// the first IPv4 address of the interface so named.
///
/// # Errors
/// A message naming the rule: not an address and no such interface, or
/// the interface has no IPv4 address.
pub fn interface_address(interface: &str) -> Result<IpAddr, String> {
    if let Ok(ip) = interface.parse::<IpAddr>() {
        return Ok(ip);
    }
    let addrs = nix::ifaddrs::getifaddrs().map_err(|e| format!("listing interfaces: {e}"))?;
    let mut found = false;
    for a in addrs.filter(|a| a.interface_name == interface) {
        found = true;
        if let Some(v4) = a.address.as_ref().and_then(|s| s.as_sockaddr_in()) {
            return Ok(IpAddr::V4(v4.ip()));
        }
    }
    Err(if found {
        format!("`{interface}` has no IPv4 address (the Go2's network is 192.168.123.0/24)")
    } else {
        format!("`{interface}` is neither an address nor an interface of this machine")
    })
}

impl Go2Section {
    /// Checks every rule and builds the settings.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `go2.` key.
    pub fn validate(&self) -> Result<Go2Settings, ConfigError> {
        let d = Go2Settings::default();
        let domain = self.domain.unwrap_or(d.domain);
        if domain > MAX_DOMAIN {
            return Err(invalid("go2.domain", "must be within 0..=232"));
        }
        let robot_timeout_ms = self.robot_timeout_ms.unwrap_or(DEFAULT_ROBOT_TIMEOUT_MS);
        if !(10..=5_000).contains(&robot_timeout_ms) {
            return Err(invalid("go2.robot_timeout_ms", "must be within 10..=5000"));
        }
        let sensor_timeout_ms = self.sensor_timeout_ms.unwrap_or(DEFAULT_SENSOR_TIMEOUT_MS);
        if !(10..=5_000).contains(&sensor_timeout_ms) {
            return Err(invalid("go2.sensor_timeout_ms", "must be within 10..=5000"));
        }
        if let Some(i) = &self.interface
            && i.trim().is_empty()
        {
            return Err(invalid(
                "go2.interface",
                "must name an interface or an address",
            ));
        }
        self.plausibility
            .validate()
            .map_err(|e| invalid(format!("go2.plausibility.{}", e.field), e.rule))?;
        Ok(Go2Settings {
            interface: self.interface.clone(),
            domain,
            sensor: self.sensor.clone(),
            calibration: self.calibration.clone(),
            shadow: self.shadow.unwrap_or(d.shadow),
            robot_timeout_s: ms_to_s(robot_timeout_ms),
            sensor_timeout_s: ms_to_s(sensor_timeout_ms),
            plausibility: self.plausibility,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_overrides_and_rules() {
        assert_eq!(
            Go2Section::default().validate().expect("defaults"),
            Go2Settings::default()
        );
        let s: Go2Section =
            toml::from_str("domain = 7\ninterface = \"lo\"\nshadow = true").expect("toml");
        let v = s.validate().expect("valid");
        assert_eq!((v.domain, v.shadow), (7, true));
        let e = toml::from_str::<Go2Section>("domain = 233")
            .expect("toml")
            .validate()
            .expect_err("out of range")
            .to_string();
        assert!(e.contains("go2.domain"), "{e}");
        assert!(
            toml::from_str::<Go2Section>("robot = \"x\"").is_err(),
            "unknown key"
        );
    }

    #[test]
    fn interfaces_resolve_or_say_why() {
        assert_eq!(interface_address("lo"), Ok(IpAddr::from([127, 0, 0, 1])));
        assert_eq!(
            interface_address("10.0.0.2"),
            Ok(IpAddr::from([10, 0, 0, 2]))
        );
        let e = interface_address("nosuch0").expect_err("no such interface");
        assert!(e.contains("nosuch0"), "{e}");
    }
}
