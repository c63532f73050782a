//! `[server]`: where the API listens, which backend runs, the token, the
//! origins allowed besides the server's own, and the connection limits
//! (docs/server.md, "Connections and timeouts").

use std::net::SocketAddr;
use std::time::Duration;

use serde::{Deserialize, Serialize};

use super::{ConfigError, invalid};

/// The default listen address.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:8080";

/// Which backend the server runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendKind {
    /// The embedded simulator (DESIGN §7).
    #[default]
    Sim,
    /// The Unitree Go1 over UDP and the MIGHTY cup over serial (DESIGN §4–5).
    Go1,
    /// The Unitree Go2 over DDS (Unitree SDK2's sport service) and the
    /// MIGHTY cup over serial.
    Go2,
    /// A ROS 2 mobile base (Twist on cmd_vel, Odometry back) and the
    /// MIGHTY cup over serial.
    Ros2,
}

impl BackendKind {
    /// The wire name.
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Sim => "sim",
            Self::Go1 => "go1",
            Self::Go2 => "go2",
            Self::Ros2 => "ros2",
        }
    }

    /// A real robot: Start needs the operator (or armed automation), and
    /// trials need their labels.
    #[must_use]
    pub fn is_robot(self) -> bool {
        matches!(self, Self::Go1 | Self::Go2 | Self::Ros2)
    }
}

/// `[server]` as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServerSection {
    /// Listen address (default 127.0.0.1:8080).
    pub listen: Option<String>,
    /// `sim` (default), `go1`, `go2` or `ros2`.
    pub backend: Option<BackendKind>,
    /// API token (default random; `TANDEM_TOKEN` and `--token` win).
    pub token: Option<String>,
    /// The automation token, for scripts (default random;
    /// `TANDEM_SCRIPT_TOKEN` and `--script-token` win).
    pub script_token: Option<String>,
    /// Origins (`http://host:port`) whose pages may open the telemetry
    /// WebSocket, besides this server's own (default none); `file://`
    /// trusts pages loaded from files (desktop apps built on them).
    pub allowed_origins: Vec<String>,
    /// Most connections at once, HTTP and WebSocket (default 1024; never
    /// above the descriptor limit − 64).
    pub max_connections: Option<usize>,
    /// A request head must be complete this long after its first byte (ms).
    pub header_timeout_ms: Option<u64>,
    /// A connection without a request is closed after this long (ms).
    pub idle_timeout_ms: Option<u64>,
    /// TCP keepalive: first probe after this long without traffic (s).
    pub tcp_keepalive_s: Option<u64>,
}

/// Validated HTTP limits (`[server]` of `tandem.toml`); the HTTP side
/// (`crate::http`) enforces them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HttpConfig {
    /// Most connections at once (HTTP and WebSocket), before the
    /// descriptor limit lowers it.
    pub max_connections: usize,
    /// A request head must be complete this long after its first byte.
    pub header_timeout: Duration,
    /// A connection without a request (fresh or keep-alive) is closed
    /// after this long.
    pub idle_timeout: Duration,
    /// TCP keepalive: first probe after this long without traffic.
    pub tcp_keepalive: Duration,
    /// `SO_SNDBUF` of each accepted socket (the kernel doubles it); `None`
    /// leaves the kernel's autotuning. A port that only streams sets it,
    /// so a peer that stops reading fills its queue within about a second
    /// instead of the seconds of stream an autotuned buffer holds.
    pub send_buffer: Option<usize>,
}

impl Default for HttpConfig {
    fn default() -> Self {
        Self {
            max_connections: 1024,
            header_timeout: Duration::from_secs(5),
            idle_timeout: Duration::from_secs(30),
            tcp_keepalive: Duration::from_secs(30),
            send_buffer: None,
        }
    }
}

/// `[server]` validated.
#[derive(Debug, Clone, PartialEq)]
pub struct ServerSettings {
    /// Where to listen.
    pub listen: SocketAddr,
    /// Connection cap and timeouts.
    pub http: HttpConfig,
    /// Which backend.
    pub backend: BackendKind,
    /// The token from the file, if any.
    pub token: Option<String>,
    /// The automation token from the file, if any.
    pub script_token: Option<String>,
    /// Allowed origins, normalised.
    pub allowed_origins: Vec<String>,
}

impl ServerSection {
    /// Checks every rule of `[server]`.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `server.` key.
    pub fn validate(&self) -> Result<ServerSettings, ConfigError> {
        let listen_text = self.listen.as_deref().unwrap_or(DEFAULT_LISTEN);
        let listen = listen_text
            .parse()
            .map_err(|_| invalid("server.listen", "must be an IP address and port"))?;
        if let Some(t) = &self.token {
            check_token(t).map_err(|rule| invalid("server.token", rule))?;
        }
        if let Some(t) = &self.script_token {
            check_token(t).map_err(|rule| invalid("server.script_token", rule))?;
            check_tokens_differ(self.token.as_deref(), t)
                .map_err(|rule| invalid("server.script_token", rule))?;
        }
        let http = self.http_config()?;
        let allowed_origins = self
            .allowed_origins
            .iter()
            .map(|o| crate::origin::normalize_allowed_origin(o))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| {
                invalid(
                    "server.allowed_origins",
                    "every entry must be an origin: http(s)://host[:port], no path; or file://",
                )
            })?;
        Ok(ServerSettings {
            listen,
            http,
            backend: self.backend.unwrap_or_default(),
            token: self.token.clone(),
            script_token: self.script_token.clone(),
            allowed_origins,
        })
    }

    /// The connection limits over their defaults.
    fn http_config(&self) -> Result<HttpConfig, ConfigError> {
        let d = HttpConfig::default();
        let max_connections = self.max_connections.unwrap_or(d.max_connections);
        if !(16..=1_000_000).contains(&max_connections) {
            return Err(invalid(
                "server.max_connections",
                "must be within 16..=1000000",
            ));
        }
        let ms = |v: Option<u64>, default: Duration| v.map_or(default, Duration::from_millis);
        let header_timeout = ms(self.header_timeout_ms, d.header_timeout);
        if !(100..=60_000).contains(&header_timeout.as_millis()) {
            return Err(invalid(
                "server.header_timeout_ms",
                "must be within 100..=60000",
            ));
        }
        let idle_timeout = ms(self.idle_timeout_ms, d.idle_timeout);
        if !(100..=600_000).contains(&idle_timeout.as_millis()) {
            return Err(invalid(
                "server.idle_timeout_ms",
                "must be within 100..=600000",
            ));
        }
        let tcp_keepalive = self
            .tcp_keepalive_s
            .map_or(d.tcp_keepalive, Duration::from_secs);
        if !(1..=3600).contains(&tcp_keepalive.as_secs()) {
            return Err(invalid("server.tcp_keepalive_s", "must be within 1..=3600"));
        }
        Ok(HttpConfig {
            max_connections,
            header_timeout,
            idle_timeout,
            tcp_keepalive,
            send_buffer: None,
        })
    }
}

/// The automation token must not be the operator's: the two roles would
/// be one.
///
/// # Errors
/// The rule, when they are the same.
pub fn check_tokens_differ(operator: Option<&str>, script: &str) -> Result<(), &'static str> {
    if operator == Some(script) {
        Err("must differ from the operator's token (the roles would be one)")
    } else {
        Ok(())
    }
}

/// A token must be 8–256 visible ASCII characters (it travels in a URL).
///
/// # Errors
/// The rule it breaks.
pub fn check_token(token: &str) -> Result<(), &'static str> {
    let ok_len = (8..=256).contains(&token.len());
    let ok_chars = token
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || b"-._~".contains(&b));
    if ok_len && ok_chars {
        Ok(())
    } else {
        Err("must be 8–256 characters of A–Z, a–z, 0–9, '-', '.', '_', '~'")
    }
}
