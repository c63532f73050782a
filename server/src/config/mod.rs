//! Server configuration: the `tandem.toml` file (every key optional,
//! unknown keys refused), laid over defaults and validated into
//! [`ServerConfig`] at start-up. Command-line flags override the file.

pub use crate::batch_config::{ExperimentsSection, RecordingsSection};
use std::net::SocketAddr;
use std::path::Path;

use serde::Deserialize;
use tandem_core::control::{StopRamp, SupervisorConfig};
use tandem_core::params::{ParamError, Params, ParamsPatch};
use tandem_core::sim::{Scenario, ScenarioError, ScenarioPatch};
use thiserror::Error;

use crate::backend::BackendKind;
use crate::backend::go1_config::{Go1Section, Go1Settings};
use crate::backend::sim::SimConfig;
use crate::http::HttpConfig;

/// Why a configuration was refused.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("reading {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Not TOML, an unknown key, or a wrong type.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// What the parser said (it names the key and line).
        message: String,
    },
    /// A value that breaks its rule.
    #[error("invalid configuration `{field}`: {rule}")]
    Invalid {
        /// The key, with its table (`control.period_us`).
        field: String,
        /// The rule.
        rule: &'static str,
    },
}

/// The file as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConfigFile {
    /// `[server]`.
    pub server: ServerSection,
    /// `[control]`.
    pub control: ControlSection,
    /// `[telemetry]`.
    pub telemetry: TelemetrySection,
    /// `[sim]`.
    pub sim: SimSection,
    /// `[go1]`: the hardware backend.
    pub go1: Go1Section,
    /// `[recordings]`: trials of the live loop.
    pub recordings: RecordingsSection,
    /// `[experiments]`: scripted batches.
    pub experiments: ExperimentsSection,
    /// `[params]`: DESIGN §6 names over the paper's defaults.
    pub params: ParamsPatch,
}

/// `[server]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServerSection {
    /// Listen address (default 127.0.0.1:8080).
    pub listen: Option<String>,
    /// `sim` (default) or `go1`.
    pub backend: Option<BackendKind>,
    /// API token (default random; `TANDEM_TOKEN` and `--token` win).
    pub token: Option<String>,
    /// Origins (`http://host:port`) whose pages may open the telemetry
    /// WebSocket, besides this server's own (default none).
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

/// `[control]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlSection {
    /// Control period (µs).
    pub period_us: u64,
    /// Spin before each deadline (µs).
    pub spin_us: u64,
    /// SCHED_FIFO priority 1–99; 0 disables.
    pub realtime_priority: u8,
    /// Lock the process's memory.
    pub lock_memory: bool,
    /// Cap on a late tick's dt (ms).
    pub max_dt_ms: f64,
    /// Stop ramp deceleration on x, y (m/s²).
    pub stop_decel_xy_m_per_s2: f64,
    /// Stop ramp deceleration in yaw (rad/s²).
    pub stop_decel_yaw_rad_per_s2: f64,
}

impl Default for ControlSection {
    fn default() -> Self {
        let ramp = StopRamp::default();
        Self {
            period_us: 2000,
            spin_us: 200,
            realtime_priority: 80,
            lock_memory: true,
            max_dt_ms: 50.0,
            stop_decel_xy_m_per_s2: ramp.decel_xy_m_per_s2,
            stop_decel_yaw_rad_per_s2: ramp.decel_yaw_rad_per_s2,
        }
    }
}

/// `[telemetry]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TelemetrySection {
    /// The pump flushes every this many ms (1–20).
    pub flush_ms: u64,
    /// Ring between the loop and the pump (ticks).
    pub ring_ticks: usize,
    /// Messages a client may fall behind before it loses the oldest.
    pub client_backlog_messages: usize,
    /// Most WebSocket clients at once.
    pub max_clients: usize,
    /// A client one send to which waits this long (ms) is evicted.
    pub evict_after_ms: u64,
    /// SCHED_FIFO priority of the pump and the async workers (0: normal).
    pub fanout_priority: u8,
}

impl Default for TelemetrySection {
    fn default() -> Self {
        Self {
            fanout_priority: 0,
            flush_ms: 2,
            ring_ticks: 16_384,
            client_backlog_messages: 1024,
            max_clients: 256,
            evict_after_ms: 2000,
        }
    }
}

/// `[sim]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSection {
    /// The operator's hand falls back to zero after this long (ms).
    pub hand_timeout_ms: u64,
    /// `[sim.world]`: scenario-file keys (DESIGN §7) for the live world,
    /// laid under every scenario started through the API.
    pub world: ScenarioPatch,
}

impl Default for SimSection {
    fn default() -> Self {
        Self {
            hand_timeout_ms: 200,
            world: ScenarioPatch::default(),
        }
    }
}

/// Validated settings of the control loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlConfig {
    /// Period (ns).
    pub period_ns: u64,
    /// Spin (ns).
    pub spin_ns: u64,
    /// dt cap (ns).
    pub max_dt_ns: u64,
    /// SCHED_FIFO priority (0: off).
    pub realtime_priority: u8,
    /// mlockall.
    pub lock_memory: bool,
    /// Supervisor settings.
    pub supervisor: SupervisorConfig,
}

/// Validated telemetry settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TelemetryConfig {
    /// Flush period (ns).
    pub flush_ns: u64,
    /// Ring length (ticks).
    pub ring_ticks: usize,
    /// Per-client backlog (messages).
    pub client_backlog_messages: usize,
    /// Client limit.
    pub max_clients: usize,
    /// A client one send to which waits this long (ms) is evicted.
    pub evict_after_ms: u64,
    /// SCHED_FIFO priority of the pump and async workers (0: normal).
    pub fanout_priority: u8,
}

/// Everything the server needs, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct ServerConfig {
    /// Where to listen.
    pub listen: SocketAddr,
    /// Connection cap and timeouts.
    pub http: HttpConfig,
    /// Which backend.
    pub backend: BackendKind,
    /// The token from the file, if any (flags and env decide the rest).
    pub token: Option<String>,
    /// Origins allowed to open the telemetry WebSocket, normalised.
    pub allowed_origins: Vec<String>,
    /// Control loop.
    pub control: ControlConfig,
    /// Telemetry.
    pub telemetry: TelemetryConfig,
    /// Sim.
    pub sim: SimConfig,
    /// The `[sim.world]` keys, laid under scenarios started live.
    pub sim_world: ScenarioPatch,
    /// The hardware backend.
    pub go1: Go1Settings,
    /// Where trials are recorded (`None`: recording off).
    pub recordings_dir: Option<std::path::PathBuf>,
    /// Experiment worker threads.
    pub experiment_workers: usize,
    /// Parameters at start.
    pub params: Params,
}

/// The default listen address.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:8080";

fn invalid(field: &str, rule: &'static str) -> ConfigError {
    ConfigError::Invalid {
        field: field.to_owned(),
        rule,
    }
}

impl Default for ServerConfig {
    fn default() -> Self {
        #[allow(clippy::expect_used)]
        ConfigFile::default()
            .validate()
            .expect("the defaults are valid")
    }
}

impl ConfigFile {
    /// Parses TOML text (`path` names it in errors).
    ///
    /// # Errors
    /// [`ConfigError::Parse`] naming the key.
    pub fn parse(text: &str, path: &str) -> Result<Self, ConfigError> {
        toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })
    }

    /// Reads and parses a file.
    ///
    /// # Errors
    /// Unreadable or unparsable.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Checks every rule and builds the domain types.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first key that breaks its rule.
    pub fn validate(&self) -> Result<ServerConfig, ConfigError> {
        let listen_text = self.server.listen.as_deref().unwrap_or(DEFAULT_LISTEN);
        let listen = listen_text
            .parse()
            .map_err(|_| invalid("server.listen", "must be an IP address and port"))?;
        if let Some(t) = &self.server.token {
            check_token(t).map_err(|rule| invalid("server.token", rule))?;
        }
        let http = http_config(&self.server)?;
        let c = &self.control;
        if !(500..=100_000).contains(&c.period_us) {
            return Err(invalid("control.period_us", "must be within 500..=100000"));
        }
        if c.spin_us >= c.period_us {
            return Err(invalid("control.spin_us", "must be < control.period_us"));
        }
        if c.realtime_priority > 99 {
            return Err(invalid(
                "control.realtime_priority",
                "must be within 0..=99",
            ));
        }
        let period_ms = c.period_us as f64 / 1000.0;
        if !(c.max_dt_ms.is_finite() && c.max_dt_ms >= period_ms && c.max_dt_ms <= 1000.0) {
            return Err(invalid(
                "control.max_dt_ms",
                "must be finite, ≥ the period and ≤ 1000",
            ));
        }
        for (field, v) in [
            ("control.stop_decel_xy_m_per_s2", c.stop_decel_xy_m_per_s2),
            (
                "control.stop_decel_yaw_rad_per_s2",
                c.stop_decel_yaw_rad_per_s2,
            ),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, "must be finite and > 0"));
            }
        }
        let t = &self.telemetry;
        if !(1..=20).contains(&t.flush_ms) {
            return Err(invalid("telemetry.flush_ms", "must be within 1..=20"));
        }
        if !(64..=1_048_576).contains(&t.ring_ticks) {
            return Err(invalid(
                "telemetry.ring_ticks",
                "must be within 64..=1048576",
            ));
        }
        if !(1..=65_536).contains(&t.client_backlog_messages) {
            return Err(invalid(
                "telemetry.client_backlog_messages",
                "must be within 1..=65536",
            ));
        }
        if t.fanout_priority > 0 && t.fanout_priority >= c.realtime_priority {
            return Err(invalid(
                "telemetry.fanout_priority",
                "must be 0, or below control.realtime_priority",
            ));
        }
        if !(1..=10_000).contains(&t.max_clients) {
            return Err(invalid("telemetry.max_clients", "must be within 1..=10000"));
        }
        if !(100..=60_000).contains(&t.evict_after_ms) {
            return Err(invalid(
                "telemetry.evict_after_ms",
                "must be within 100..=60000",
            ));
        }
        let allowed_origins = self
            .server
            .allowed_origins
            .iter()
            .map(|o| crate::api::normalize_origin(o))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| {
                invalid(
                    "server.allowed_origins",
                    "every entry must be an origin: http(s)://host[:port], no path",
                )
            })?;
        if !(1..=60_000).contains(&self.sim.hand_timeout_ms) {
            return Err(invalid("sim.hand_timeout_ms", "must be within 1..=60000"));
        }
        let scenario = Scenario::default().patched(&self.sim.world);
        scenario
            .validate()
            .map_err(|ScenarioError { field, rule }| {
                invalid(&format!("sim.world.{field}"), rule)
            })?;
        let go1 = self.go1.validate()?;
        let mut params = Params::default();
        params
            .apply(&self.params)
            .map_err(|ParamError { field, rule }| invalid(&format!("params.{field}"), rule))?;
        Ok(ServerConfig {
            listen,
            http,
            backend: self.server.backend.unwrap_or_default(),
            token: self.server.token.clone(),
            allowed_origins,
            control: ControlConfig {
                period_ns: c.period_us * 1000,
                spin_ns: c.spin_us * 1000,
                max_dt_ns: (c.max_dt_ms * 1e6) as u64,
                realtime_priority: c.realtime_priority,
                lock_memory: c.lock_memory,
                supervisor: SupervisorConfig {
                    stop_ramp: StopRamp {
                        decel_xy_m_per_s2: c.stop_decel_xy_m_per_s2,
                        decel_yaw_rad_per_s2: c.stop_decel_yaw_rad_per_s2,
                    },
                },
            },
            telemetry: TelemetryConfig {
                flush_ns: t.flush_ms * 1_000_000,
                ring_ticks: t.ring_ticks,
                client_backlog_messages: t.client_backlog_messages,
                max_clients: t.max_clients,
                evict_after_ms: t.evict_after_ms,
                fanout_priority: t.fanout_priority,
            },
            sim: SimConfig {
                hand_timeout_s: self.sim.hand_timeout_ms as f64 / 1000.0,
                scenario,
            },
            sim_world: self.sim.world,
            go1,
            recordings_dir: self.recordings.enabled.then(|| self.recordings.dir.clone()),
            experiment_workers: match self.experiments.workers {
                0 => std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
                n if n <= 64 => n,
                _ => return Err(invalid("experiments.workers", "must be within 0..=64")),
            },
            params,
        })
    }
}

/// The `[server]` connection limits over their defaults.
fn http_config(s: &ServerSection) -> Result<HttpConfig, ConfigError> {
    let d = HttpConfig::default();
    let max_connections = s.max_connections.unwrap_or(d.max_connections);
    if !(16..=1_000_000).contains(&max_connections) {
        return Err(invalid(
            "server.max_connections",
            "must be within 16..=1000000",
        ));
    }
    let ms = |v: Option<u64>, default: std::time::Duration| {
        v.map_or(default, std::time::Duration::from_millis)
    };
    let header_timeout = ms(s.header_timeout_ms, d.header_timeout);
    if !(100..=60_000).contains(&header_timeout.as_millis()) {
        return Err(invalid(
            "server.header_timeout_ms",
            "must be within 100..=60000",
        ));
    }
    let idle_timeout = ms(s.idle_timeout_ms, d.idle_timeout);
    if !(100..=600_000).contains(&idle_timeout.as_millis()) {
        return Err(invalid(
            "server.idle_timeout_ms",
            "must be within 100..=600000",
        ));
    }
    let tcp_keepalive = s
        .tcp_keepalive_s
        .map_or(d.tcp_keepalive, std::time::Duration::from_secs);
    if !(1..=3600).contains(&tcp_keepalive.as_secs()) {
        return Err(invalid("server.tcp_keepalive_s", "must be within 1..=3600"));
    }
    Ok(HttpConfig {
        max_connections,
        header_timeout,
        idle_timeout,
        tcp_keepalive,
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_file_is_valid_and_the_defaults() {
        let text = include_str!("../../tandem.toml");
        let file = ConfigFile::parse(text, "tandem.toml").expect("parses");
        assert_eq!(file.validate().expect("valid"), ServerConfig::default());
        let d = ServerConfig::default();
        assert_eq!(d.listen.to_string(), DEFAULT_LISTEN);
        assert_eq!(d.backend, BackendKind::Sim);
        assert_eq!(d.control.period_ns, 2_000_000);
        assert_eq!(d.params, Params::default());
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_key() {
        for text in [
            "[control]\nperiod = 2",
            "[params]\nmass = 3",
            "colour = 1",
            "[sim]\nx=1",
            "[sim.world]\nspeed = 1",
        ] {
            let e = ConfigFile::parse(text, "t.toml").expect_err(text);
            let msg = e.to_string();
            assert!(msg.contains("unknown field"), "{msg}");
        }
    }

    #[test]
    fn rules_name_the_field() {
        let cases = [
            ("[control]\nperiod_us = 10", "control.period_us"),
            ("[control]\nspin_us = 5000", "control.spin_us"),
            ("[control]\nmax_dt_ms = 1.0", "control.max_dt_ms"),
            (
                "[control]\nstop_decel_xy_m_per_s2 = -1.0",
                "control.stop_decel_xy_m_per_s2",
            ),
            ("[telemetry]\nflush_ms = 50", "telemetry.flush_ms"),
            (
                "[telemetry]\nfanout_priority = 90",
                "telemetry.fanout_priority",
            ),
            ("[server]\nlisten = \"nowhere\"", "server.listen"),
            ("[server]\ntoken = \"a b\"", "server.token"),
            ("[server]\nmax_connections = 2", "server.max_connections"),
            (
                "[server]\nheader_timeout_ms = 0",
                "server.header_timeout_ms",
            ),
            (
                "[server]\nidle_timeout_ms = 9000000",
                "server.idle_timeout_ms",
            ),
            ("[server]\ntcp_keepalive_s = 0", "server.tcp_keepalive_s"),
            (
                "[server]\nallowed_origins = [\"http://lab/x\"]",
                "server.allowed_origins",
            ),
            (
                "[telemetry]\nevict_after_ms = 10",
                "telemetry.evict_after_ms",
            ),
            ("[params]\nmass_xy = -1.0", "params.mass_xy"),
            ("[sim.world]\nsensor_hz = 0.0", "sim.world.sensor_hz"),
            ("[params]\nzeta_low = 5.0", "params.zeta_low"),
        ];
        for (text, field) in cases {
            let e = ConfigFile::parse(text, "t.toml")
                .expect("parses")
                .validate()
                .expect_err(text);
            assert!(
                matches!(&e, ConfigError::Invalid { field: f, .. } if f == field),
                "{text}: {e}"
            );
        }
    }

    #[test]
    fn params_and_backend_from_the_file() {
        let c = ConfigFile::parse(
            "[server]\nbackend = \"go1\"\n[params]\nbap = false\ndamping_mode = \"high\"",
            "t",
        )
        .expect("parses")
        .validate()
        .expect("valid");
        assert_eq!(c.backend, BackendKind::Go1);
        assert!(!c.params.bap);
    }

    #[test]
    fn allowed_origins_are_normalised_and_the_eviction_bound_read() {
        let c = ConfigFile::parse(
            "[server]\nallowed_origins = [\"HTTP://Dash.Lab:80/\", \"https://x:8443\"]\n\
             [telemetry]\nevict_after_ms = 500",
            "t",
        )
        .expect("parses")
        .validate()
        .expect("valid");
        assert_eq!(c.allowed_origins, ["http://dash.lab", "https://x:8443"]);
        assert_eq!(c.telemetry.evict_after_ms, 500);
        assert_eq!(ServerConfig::default().telemetry.evict_after_ms, 2000);
    }

    #[test]
    fn tokens() {
        assert!(check_token("abcdefgh").is_ok());
        assert!(check_token("short").is_err());
        assert!(check_token("has space in it").is_err());
        assert!(check_token("quote\"quote").is_err());
    }
}
