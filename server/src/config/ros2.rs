//! The `[ros2]` table of `tandem.toml` (and `tandem serve --ros2
//! --ros2-domain N --ros2-namespace NS --ros2-control`): Tandem as a ROS 2
//! participant on DDS, off by default. It publishes only, unless control
//! is asked for: then, and only then, it reads the e-stop and stop topics
//! (a ROS 2 graph has no authentication; anyone on the domain could
//! write them). The namespace may not be the root: Tandem publishes the
//! command it computes on `cmd_vel`, and `/cmd_vel` is what robot base
//! drivers subscribe to, so a driver on the graph would obey it.

use serde::Deserialize;
use tandem_core::ros2::names::check_namespace;

use super::{ConfigError, invalid};

/// The namespace Tandem's topics go under by default.
pub const DEFAULT_NAMESPACE: &str = "/tandem";

/// The largest domain id: DDS's port mapping (7400 + 250 · domain + …)
/// leaves the UDP port range beyond it.
pub const MAX_DOMAIN: u16 = 232;

/// `[ros2]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Ros2Section {
    /// Join the ROS 2 graph.
    pub enabled: bool,
    /// The DDS domain (ROS_DOMAIN_ID; default 0).
    pub domain: Option<u16>,
    /// The namespace (default `/tandem`).
    pub namespace: Option<String>,
    /// Read the e-stop and stop topics.
    pub control: bool,
}

/// The participant's settings, validated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Ros2Config {
    /// Join the ROS 2 graph.
    pub enabled: bool,
    /// The DDS domain.
    pub domain: u16,
    /// The namespace, absolute.
    pub namespace: String,
    /// The e-stop and stop topics are read (without: no reader at all).
    pub control: bool,
}

impl Default for Ros2Config {
    fn default() -> Self {
        Self {
            enabled: false,
            domain: 0,
            namespace: DEFAULT_NAMESPACE.to_owned(),
            control: false,
        }
    }
}

impl Ros2Config {
    /// The rules of the domain and the namespace, for after flags are laid
    /// over.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming `ros2.domain` or `ros2.namespace`.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.domain > MAX_DOMAIN {
            return Err(invalid(
                "ros2.domain",
                "must be within 0..=232 (DDS's port mapping; ROS 2 advises 0..=101)",
            ));
        }
        check_namespace(&self.namespace).map_err(|e| invalid("ros2.namespace", e.rule))?;
        if self.namespace == "/" {
            return Err(invalid(
                "ros2.namespace",
                "must not be the root: Tandem's command would be /cmd_vel, the topic robot drivers obey",
            ));
        }
        Ok(())
    }
}

impl Ros2Section {
    /// The participant's settings.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the key.
    pub fn validate(&self) -> Result<Ros2Config, ConfigError> {
        let config = Ros2Config {
            enabled: self.enabled,
            domain: self.domain.unwrap_or(0),
            namespace: self
                .namespace
                .clone()
                .unwrap_or_else(|| DEFAULT_NAMESPACE.to_owned()),
            control: self.control,
        };
        config.check()?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn off_and_read_only_by_default() {
        let c = Ros2Section::default().validate().expect("ok");
        assert_eq!(c, Ros2Config::default());
        assert!(!c.enabled && !c.control);
        assert_eq!(c.namespace, "/tandem");
    }

    #[test]
    fn the_domain_and_namespace_rules_name_the_key() {
        let domain = Ros2Section {
            domain: Some(233),
            ..Ros2Section::default()
        };
        let e = domain.validate().expect_err("233").to_string();
        assert!(e.contains("ros2.domain") && e.contains("0..=232"), "{e}");
        for (ns, rule) in [
            ("tandem", "start with '/'"),
            ("/tandem/", "slash"),
            ("/tan-dem", "ASCII"),
            ("/1x", "digit"),
            ("/", "robot drivers obey"),
        ] {
            let s = Ros2Section {
                namespace: Some(ns.into()),
                ..Ros2Section::default()
            };
            let e = s.validate().expect_err(ns).to_string();
            assert!(
                e.contains("ros2.namespace") && e.contains(rule),
                "{ns}: {e}"
            );
        }
        let ok = Ros2Section {
            enabled: true,
            domain: Some(42),
            namespace: Some("/lab/dog_1".into()),
            control: true,
        };
        let c = ok.validate().expect("ok");
        assert_eq!((c.domain, c.namespace.as_str()), (42, "/lab/dog_1"));
    }
}
