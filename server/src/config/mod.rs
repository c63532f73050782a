//! Server configuration: the `tandem.toml` file (every key optional,
//! unknown keys refused), laid over defaults and validated into
//! [`ServerConfig`] at start-up. Command-line flags override the file.
//!
//! One file per table, each with its section as written and its validated
//! settings: [`server`] (listen, token, origins, connection limits),
//! [`control`], [`telemetry`], [`sim`], [`go1`] (with the sensor's
//! plausibility gate), [`recordings`] (`[recordings]`, `[experiments]`).
//! `[params]` is `tandem_core::params`' own patch. The backends, the
//! control thread and the HTTP side take their settings from here; this
//! module depends on none of them (only on the links' wire defaults).

pub mod control;
pub mod foxglove;
pub mod go1;
pub mod go2;
pub mod recordings;
pub mod ros2;
pub mod ros2_base;
pub mod server;
pub mod sim;
pub mod telemetry;

use std::net::SocketAddr;
use std::path::Path;

use serde::Deserialize;
use tandem_core::params::{ParamError, Params, ParamsPatch};
use tandem_core::sim::ScenarioPatch;
use thiserror::Error;

pub use control::{ControlConfig, ControlSection};
pub use foxglove::{FoxgloveConfig, FoxgloveSection};
pub use go1::{Go1Section, Go1Settings};
pub use go2::{Go2Section, Go2Settings};
pub use recordings::{DEFAULT_MAX_TRIAL_COMMANDS, ExperimentsSection, RecordingsSection};
pub use ros2::{Ros2Config, Ros2Section};
pub use ros2_base::{Ros2BaseSection, Ros2BaseSettings};
pub use server::{
    BackendKind, DEFAULT_LISTEN, HttpConfig, ServerSection, check_token, check_tokens_differ,
};
pub use sim::{SimConfig, SimSection};
pub use telemetry::{TelemetryConfig, TelemetrySection};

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

/// The one way a table refuses a value: the key with its table and the
/// rule it breaks.
pub(crate) fn invalid(field: impl Into<String>, rule: &'static str) -> ConfigError {
    ConfigError::Invalid {
        field: field.into(),
        rule,
    }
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
    /// `[go2]`: the Go2 (DDS) backend.
    pub go2: Go2Section,
    /// `[recordings]`: trials of the live loop.
    pub recordings: RecordingsSection,
    /// `[experiments]`: scripted batches.
    pub experiments: ExperimentsSection,
    /// `[params]`: DESIGN §6 names over the paper's defaults.
    pub params: ParamsPatch,
    /// `[foxglove]`: the Foxglove WebSocket port.
    pub foxglove: FoxgloveSection,
    /// `[drive]`: manual drive's limits and lease.
    pub drive: tandem_core::control::DriveLimits,
    /// `[ros2]`: the ROS 2 participant.
    pub ros2: Ros2Section,
    /// `[ros2_base]`: a ROS 2 mobile base as the robot.
    pub ros2_base: Ros2BaseSection,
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
    /// The automation token (scripts), if set; without one the server
    /// makes a random one and prints it.
    pub script_token: Option<String>,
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
    /// The Go2 backend.
    pub go2: Go2Settings,
    /// Where trials are recorded (`None`: recording off).
    pub recordings_dir: Option<std::path::PathBuf>,
    /// `[recordings] on_failure`.
    pub recordings_on_failure: crate::recorder::OnFailure,
    /// `[recordings] min_free_minutes`, checked.
    pub recordings_min_free_minutes: f64,
    /// `[recordings] max_trial_commands`, checked.
    pub recordings_max_trial_commands: usize,
    /// Experiment worker threads.
    pub experiment_workers: usize,
    /// Parameters at start.
    pub params: Params,
    /// The Foxglove WebSocket port.
    pub foxglove: FoxgloveConfig,
    /// The ROS 2 participant.
    pub ros2: Ros2Config,
    /// `--backend ros2`'s base.
    pub ros2_base: Ros2BaseSettings,
}

impl Default for ServerConfig {
    fn default() -> Self {
        ConfigFile::default()
            .validate()
            .expect("the defaults are valid")
    }
}

impl ServerConfig {
    /// The MIGHTY calibration file the robot backend `kind` loads (`None`:
    /// the authors' constants, or the simulator).
    #[must_use]
    pub fn calibration_file(&self, kind: BackendKind) -> Option<&std::path::Path> {
        match kind {
            BackendKind::Sim => None,
            BackendKind::Go1 => self.go1.calibration.as_deref(),
            BackendKind::Go2 => self.go2.calibration.as_deref(),
            BackendKind::Ros2 => self.ros2_base.calibration.as_deref(),
        }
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

    /// Checks every rule and builds the domain types, table by table in
    /// the file's order (`[server]`, `[control]`, `[telemetry]`, `[sim]`,
    /// `[go1]`, `[params]`, `[experiments]`).
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first key that breaks its rule.
    pub fn validate(&self) -> Result<ServerConfig, ConfigError> {
        let server = self.server.validate()?;
        let mut control = self.control.validate()?;
        self.drive
            .validate()
            .map_err(|ParamError { field, rule }| invalid(field, rule))?;
        control.supervisor.drive = self.drive;
        let telemetry = self.telemetry.validate(&self.control)?;
        let sim = self.sim.validate()?;
        let go1 = self.go1.validate()?;
        let go2 = self.go2.validate()?;
        let mut params = Params::default();
        params
            .apply(&self.params)
            .map_err(|ParamError { field, rule }| invalid(format!("params.{field}"), rule))?;
        Ok(ServerConfig {
            listen: server.listen,
            http: server.http,
            backend: server.backend,
            token: server.token,
            script_token: server.script_token,
            allowed_origins: server.allowed_origins,
            control,
            telemetry,
            sim,
            sim_world: self.sim.world,
            go1,
            go2,
            recordings_dir: self.recordings.dir(),
            recordings_on_failure: self.recordings.on_failure,
            recordings_min_free_minutes: self.recordings.min_free_minutes()?,
            recordings_max_trial_commands: self.recordings.max_trial_commands()?,
            experiment_workers: self.experiments.validate()?,
            params,
            foxglove: self.foxglove.validate()?,
            ros2: self.ros2.validate()?,
            ros2_base: self.ros2_base.validate()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_example_file_is_valid_and_the_defaults() {
        let text = include_str!("../../../tandem.toml");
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
            "[drive]\nspeed = 1",
            "[foxglove]\nport = 1",
            "[ros2]\ndomain_id = 1",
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
            ("[drive]\nv_max_xy = 0.9", "drive.v_max_xy"),
            ("[drive]\nlease_ms = 5", "drive.lease_ms"),
            ("[foxglove]\nlisten = \"0.0.0.0:8765\"", "foxglove.listen"),
            ("[ros2]\ndomain = 300", "ros2.domain"),
            ("[ros2]\nnamespace = \"tandem\"", "ros2.namespace"),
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
