//! `tandem doctor [--config tandem.toml] [--backend go1|go2] [--robot ADDR]
//! [--interface IFACE --domain N] [--sensor PATH] [--calibration FILE]
//! [--json]`: the pre-flight before a session at the robot
//! (docs/hardware.md, "Pre-flight"). Opens the robot's link (the Go1's
//! UDP, or the Go2's DDS) and the MIGHTY link with the settings
//! `serve --backend go1|go2` would use, runs
//! the real control loop for a few seconds, and prints one table (or one
//! JSON object): check, measured value, limit, pass/fail, and what to do.
//! Exits non-zero naming the first failed check. Only the stand command
//! (the Go2: StopMove and zero Moves) is ever sent: nothing here moves the
//! robot.

use std::io::Write;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::preflight::{
    Measurements, ROBOT_WINDOW_S, RobotLinkMeasurement, SENSOR_WINDOW_S, VacuumExpectation, judge,
};
use tandem_core::protocol::preflight::{CheckStatus, PreflightReport};
use tandem_server::backend::BackendKind;
use tandem_server::config::go2::interface_address;
use tandem_server::links::go1_udp::Go1LinkConfig;
use tandem_server::links::go2::Go2LinkConfig;
use tandem_server::links::mighty_serial::SerialConfig;
use tandem_server::preflight::live::host_of;
use tandem_server::preflight::sensor::SensorExpectation;
use tandem_server::preflight::{calibration, go2_robot, robot, sensor};

use super::serve::{BackendArg, Go1Args, ServeArgs, resolve, runtime};
use crate::bench::control_loop::{BenchConfig, bench_loop};

/// `--vacuum`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VacuumArg {
    /// The object is on the cup.
    Present,
    /// Nothing on the cup (a no-load check).
    Absent,
}

/// Arguments of `tandem doctor`.
#[derive(Debug, Args)]
pub struct DoctorArgs {
    /// Configuration file, as for `serve` (its `[go1]` or `[go2]` table).
    #[arg(long, value_name = "tandem.toml")]
    pub config: Option<PathBuf>,
    /// The robot: go1 (default) or go2.
    #[arg(long, value_enum)]
    pub backend: Option<BackendArg>,
    #[command(flatten)]
    pub go1: Go1Args,
    /// The rate the cup is meant to send, Hz (the paper's: 10).
    #[arg(long, default_value_t = 10.0, value_parser = parse_sensor_hz)]
    pub sensor_hz: f64,
    /// Assert the vacuum: present (object on) or absent (no load).
    #[arg(long, value_enum)]
    pub vacuum: Option<VacuumArg>,
    /// How long the host's loop runs, s (0.5 … 60).
    #[arg(long, default_value_t = 5.0, value_parser = parse_loop_seconds)]
    pub loop_seconds: f64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

fn parse_within(
    text: &str,
    range: std::ops::RangeInclusive<f64>,
    unit: &str,
) -> Result<f64, String> {
    let x: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if x.is_finite() && range.contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "must be finite and within {} … {} {unit}",
            range.start(),
            range.end()
        ))
    }
}

/// `--sensor-hz`: 0.1 … 1000 Hz (the stand-in's range).
fn parse_sensor_hz(text: &str) -> Result<f64, String> {
    parse_within(text, 0.1..=1000.0, "Hz")
}

/// `--loop-seconds`: 0.5 … 60 s.
fn parse_loop_seconds(text: &str) -> Result<f64, String> {
    parse_within(text, 0.5..=60.0, "s")
}

/// Runs the pre-flight and prints it; `Err` names the first failed check.
///
/// # Errors
/// Bad flags or configuration, a socket that cannot be bound, or a failed
/// check.
pub fn run(args: &DoctorArgs) -> anyhow::Result<()> {
    let on_go2 = args.backend == Some(BackendArg::Go2);
    match args.backend {
        Some(BackendArg::Sim) => {
            anyhow::bail!("--backend sim: the pre-flight checks a robot (go1 or go2)")
        }
        Some(BackendArg::Ros2) => {
            anyhow::bail!(
                "--backend ros2: the pre-flight has no checks for a ROS 2 base yet (go1 or go2)"
            )
        }
        _ => {}
    }
    let mut config = resolve(&ServeArgs {
        config: args.config.clone(),
        backend: Some(if on_go2 {
            BackendArg::Go2
        } else {
            BackendArg::Go1
        }),
        go1: args.go1.clone(),
        ..ServeArgs::default()
    })?;
    let (go1, go2) = (config.go1.clone(), config.go2.clone());
    let window = Duration::from_secs_f64(ROBOT_WINDOW_S);
    // The robot and the sensor are measured side by side: separate links,
    // separate threads, and the robot's window fits in the sensor's.
    let robot_thread = if on_go2 {
        let interface = go2
            .interface
            .as_deref()
            .map(interface_address)
            .transpose()
            .map_err(|rule| anyhow::anyhow!("go2.interface: {rule}"))?;
        let network = match &go2.interface {
            Some(i) => format!("DDS domain {} on {i}", go2.domain),
            None => format!("DDS domain {}", go2.domain),
        };
        progress(&format!(
            "robot on {network} (discovery, then {ROBOT_WINDOW_S} s) and sensor ({SENSOR_WINDOW_S} s)…"
        ));
        let link = Go2LinkConfig {
            domain: go2.domain,
            interface,
        };
        std::thread::Builder::new()
            .name("doctor-robot".into())
            .spawn(move || {
                go2_robot::measure(&link, network, window)
                    .map(RobotLinkMeasurement::Go2)
                    .map_err(anyhow::Error::from)
            })
            .context("starting the robot measurement")?
    } else {
        let link = Go1LinkConfig {
            robot_addr: go1.robot_addr,
            local_port: go1.local_port,
            level_flag: go1.level_flag,
            stand: go1.stand,
            ..Go1LinkConfig::default()
        };
        progress(&format!(
            "robot {} ({ROBOT_WINDOW_S} s) and sensor ({SENSOR_WINDOW_S} s)…",
            go1.robot_addr
        ));
        std::thread::Builder::new()
            .name("doctor-robot".into())
            .spawn(move || {
                robot::measure(&link, window)
                    .map(RobotLinkMeasurement::Go1)
                    .map_err(anyhow::Error::from)
            })
            .context("starting the robot measurement")?
    };
    let (sensor_port, calibration_file, plausibility) = if on_go2 {
        (
            go2.sensor.clone(),
            go2.calibration.clone(),
            go2.plausibility,
        )
    } else {
        (
            go1.sensor.clone(),
            go1.calibration.clone(),
            go1.plausibility,
        )
    };
    let (cal, calibration) = calibration::load(calibration_file.as_deref());
    let serial = SerialConfig {
        port: sensor_port,
        calibration: cal,
        plausibility,
        ..SerialConfig::default()
    };
    let sensor = sensor::measure(
        &serial,
        Duration::from_secs_f64(SENSOR_WINDOW_S),
        SensorExpectation {
            rate_hz: args.sensor_hz,
            vacuum: match args.vacuum {
                None => VacuumExpectation::Any,
                Some(VacuumArg::Present) => VacuumExpectation::Present,
                Some(VacuumArg::Absent) => VacuumExpectation::Absent,
            },
        },
    );
    let robot = robot_thread
        .join()
        .map_err(|_| anyhow::anyhow!("the robot measurement panicked"))?
        .context("the robot link")?;
    progress(&format!("host loop ({} s)…", args.loop_seconds));
    // The real control loop on the simulator (no robot, no recording),
    // measured as `tandem bench loop` measures it.
    config.backend = BackendKind::Sim;
    config.recordings_dir = None;
    let period_us = config.control.period_ns as f64 / 1e3;
    let fanout = config.telemetry.fanout_priority;
    let bench = BenchConfig {
        seconds: args.loop_seconds,
        clients: vec![0],
        foxglove_clients: 0,
        server: config,
    };
    let phases = runtime(fanout)?
        .block_on(bench_loop(&bench))
        .context("running the control loop")?;
    let phase = phases.first().context("the loop ran no phase")?;
    let host = host_of(&phase.loop_stats, period_us, phase.seconds, &phase.realtime);
    let report = judge(&Measurements {
        robot,
        sensor,
        calibration,
        host,
    });
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        write!(out, "{}", table(&report))?;
    }
    out.flush()?;
    match &report.first_failed {
        None => Ok(()),
        Some(name) => anyhow::bail!("pre-flight failed: `{name}` (see its hint)"),
    }
}

fn progress(what: &str) {
    eprintln!("doctor: {what}");
}

/// The report as a text table, each failure followed by its hint.
#[must_use]
pub fn table(report: &PreflightReport) -> String {
    let mut s = format!("{:<17} {:<6} {:<60} limit\n", "check", "", "value");
    for c in &report.checks {
        let mark = match c.status {
            CheckStatus::Pass => "pass",
            CheckStatus::Fail => "FAIL",
            CheckStatus::Skipped => "skip",
        };
        s += &format!("{:<17} {mark:<6} {:<60} {}\n", c.name, c.value, c.limit);
        if !c.hint.is_empty() {
            s += &format!("{:<17} {:<6} → {}\n", "", "", c.hint);
        }
    }
    s += &match &report.first_failed {
        None => "all checks passed\n".to_owned(),
        Some(name) => format!("first failed check: {name}\n"),
    };
    s
}
