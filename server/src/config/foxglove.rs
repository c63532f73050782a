//! The `[foxglove]` table of `tandem.toml` (and `tandem serve --foxglove
//! ADDR --foxglove-allow-remote --foxglove-control`): the Foxglove
//! WebSocket port, off by default. The protocol has no authentication, so
//! a non-loopback address must be allowed explicitly, and the port is
//! read-only (no parameter sets, no services but the e-stop) unless
//! control is asked for.

use std::net::SocketAddr;

use serde::Deserialize;

use super::{ConfigError, invalid};

/// `[foxglove]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FoxgloveSection {
    /// Where to serve (`127.0.0.1:8765`); absent: off.
    pub listen: Option<String>,
    /// Allow a non-loopback `listen`.
    pub allow_remote: bool,
    /// Allow parameter sets and the start/stop/reset services.
    pub control: bool,
    /// Clients at once (default 32).
    pub max_clients: Option<usize>,
}

/// The Foxglove port, validated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FoxgloveConfig {
    /// Where to serve; `None`: off.
    pub listen: Option<SocketAddr>,
    /// A non-loopback `listen` is allowed.
    pub allow_remote: bool,
    /// Parameter sets and services other than the e-stop are allowed.
    pub control: bool,
    /// Clients at once.
    pub max_clients: usize,
}

/// Clients at once by default: the 20 a load test asks for, and room.
pub const DEFAULT_MAX_CLIENTS: usize = 32;

impl Default for FoxgloveConfig {
    fn default() -> Self {
        Self {
            listen: None,
            allow_remote: false,
            control: false,
            max_clients: DEFAULT_MAX_CLIENTS,
        }
    }
}

impl FoxgloveConfig {
    /// The rule of a remote address, for after flags are laid over.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] for a non-loopback `listen` not allowed.
    pub fn check(&self) -> Result<(), ConfigError> {
        match self.listen {
            Some(addr) if !addr.ip().is_loopback() && !self.allow_remote => Err(invalid(
                "foxglove.listen",
                "a non-loopback address needs allow_remote = true (--foxglove-allow-remote): \
                 the Foxglove protocol has no authentication",
            )),
            _ => Ok(()),
        }
    }
}

impl FoxgloveSection {
    /// The port's settings.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the key.
    pub fn validate(&self) -> Result<FoxgloveConfig, ConfigError> {
        let listen = match &self.listen {
            None => None,
            Some(text) => Some(text.parse().map_err(|_| {
                invalid(
                    "foxglove.listen",
                    "must be an IP address and port (127.0.0.1:8765)",
                )
            })?),
        };
        let max_clients = self.max_clients.unwrap_or(DEFAULT_MAX_CLIENTS);
        if !(1..=256).contains(&max_clients) {
            return Err(invalid("foxglove.max_clients", "must be within 1..=256"));
        }
        let config = FoxgloveConfig {
            listen,
            allow_remote: self.allow_remote,
            control: self.control,
            max_clients,
        };
        config.check()?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(listen: &str, allow_remote: bool) -> FoxgloveSection {
        FoxgloveSection {
            listen: Some(listen.into()),
            allow_remote,
            ..FoxgloveSection::default()
        }
    }

    #[test]
    fn off_by_default_and_remote_only_when_allowed() {
        assert_eq!(
            FoxgloveSection::default().validate().expect("ok"),
            FoxgloveConfig::default()
        );
        let local = section("127.0.0.1:8765", false)
            .validate()
            .expect("loopback");
        assert!(!local.control, "read-only unless asked");
        let e = section("0.0.0.0:8765", false)
            .validate()
            .expect_err("remote");
        assert!(
            e.to_string().contains("foxglove.listen") && e.to_string().contains("allow_remote"),
            "{e}"
        );
        assert!(section("0.0.0.0:8765", true).validate().is_ok());
        let e = section("localhost", false).validate().expect_err("no port");
        assert!(e.to_string().contains("foxglove.listen"), "{e}");
        let many = FoxgloveSection {
            max_clients: Some(0),
            ..FoxgloveSection::default()
        };
        assert!(
            many.validate()
                .expect_err("0")
                .to_string()
                .contains("foxglove.max_clients")
        );
    }
}
