//! The Go2 backend: the Unitree Go2's sport service over DDS
//! ([`crate::links::go2`]) and the MIGHTY cup over its serial port.
//!
//! Per tick, on the control thread: `read` drains the states the DDS
//! thread took, takes the latest MIGHTY sample, and classifies both links
//! against their timeouts (no fresh state for 100 ms, no sample for
//! 300 ms), exactly as the Go1 backend does; `command` pushes one
//! [`Go2Command`] into the DDS thread's ring. The fault policy is the
//! loop's (`tandem_core::control::fault_policy`); this backend adds the
//! Go1 backend's belt-and-braces rule: it never asks for a Move while a
//! link it reported is not ok, the vacuum is lost, a stop was forced, or
//! a velocity is not finite. Stand here is the Go2's stop: StopMove and a
//! zero Move, sent by the DDS thread on entering it and repeated.

use std::sync::Arc;
use std::time::{Duration, Instant};

use tandem_core::control::{DriveMode, LinkStatus, RobotCommand};

use super::cup_side::{CupError, CupSide};
use super::go2_status::Go2Status;
use super::{Backend, BackendKind, EmergencyStop, SensorReading, TickTime};
use crate::config::Go2Settings;
use crate::config::go2::interface_address;
use crate::links::go2::{Go2Command, Go2ForceStop, Go2Link, Go2LinkConfig, Go2LinkError};
use crate::links::pressure_recorder::PressureRecorder;

/// Why the Go2 backend could not start.
#[derive(Debug, thiserror::Error)]
pub enum Go2BackendError {
    /// The cup's calibration file or serial port.
    #[error(transparent)]
    Cup(#[from] CupError),
    /// The interface setting.
    #[error("go2.interface: {0}")]
    Interface(String),
    /// DDS.
    #[error(transparent)]
    Link(#[from] Go2LinkError),
}

/// What the API keeps of the Go2 backend.
#[derive(Debug, Clone)]
pub struct Go2Handle {
    /// Link health for `GET /api/state` and the live pre-flight.
    pub status: Arc<Go2Status>,
    /// Raw pressures for `POST /api/calibration/record` and the live
    /// pre-flight's bias check.
    pub recorder: Arc<PressureRecorder>,
    /// The calibration file loaded at start (`None`: the authors'
    /// constants): the live pre-flight checks it again.
    pub calibration: Option<std::path::PathBuf>,
}

#[derive(Debug)]
struct Go2Stop(Go2ForceStop);

impl EmergencyStop for Go2Stop {
    fn command_zero(&self) {
        // The DDS thread sends StopMove within one poll and only stops
        // from then on, whatever the control thread still asks; the hook
        // exits the process next, so this waits for the StopMove to leave.
        self.0.force_and_wait();
    }
}

/// The Go2 + MIGHTY backend.
#[derive(Debug)]
pub struct Go2Backend {
    link: Go2Link,
    cup: CupSide,
    robot_timeout: Duration,
    links_ok: bool,
    vacuum_lost: bool,
    stop: Arc<Go2Stop>,
    status: Arc<Go2Status>,
}

/// A state's f32 as telemetry carries it: no NaN on the wire.
fn finite_or_zero(x: f32) -> f64 {
    if x.is_finite() { f64::from(x) } else { 0.0 }
}

fn age_s(age: Option<Duration>) -> f64 {
    age.map_or(f64::INFINITY, |d| d.as_secs_f64())
}

impl Go2Backend {
    /// Loads the calibration, opens the DDS link and the serial port.
    ///
    /// # Errors
    /// [`Go2BackendError`] naming the file, interface, DDS entity or port.
    pub fn open(settings: &Go2Settings) -> Result<(Self, Go2Handle), Go2BackendError> {
        let interface = settings
            .interface
            .as_deref()
            .map(interface_address)
            .transpose()
            .map_err(Go2BackendError::Interface)?;
        let cup = CupSide::open(
            settings.sensor.as_deref(),
            settings.calibration.as_deref(),
            settings.plausibility,
            settings.sensor_timeout_s,
        )?;
        let sensor = cup.link();
        let link = Go2Link::open(&Go2LinkConfig {
            domain: settings.domain,
            interface,
        })?;
        let status = Arc::new(Go2Status::new(
            (settings.domain, settings.interface.clone()),
            link.health(),
            sensor.path().to_owned(),
            sensor.health_reader(),
            sensor.gate_board(),
        ));
        let handle = Go2Handle {
            status: Arc::clone(&status),
            recorder: sensor.recorder(),
            calibration: settings.calibration.clone(),
        };
        let backend = Self {
            stop: Arc::new(Go2Stop(link.force_stop())),
            cup,
            link,
            robot_timeout: Duration::from_secs_f64(settings.robot_timeout_s),
            links_ok: false,
            vacuum_lost: false,
            status,
        };
        Ok((backend, handle))
    }

    /// The tick's command, after this backend's own rule.
    fn go2_command(&self, command: &RobotCommand) -> Go2Command {
        let walking = command.drive == DriveMode::Walk;
        // The supervisor never outputs a non-finite velocity (DESIGN §8);
        // should one get here anyway, the robot stops.
        let finite = command.velocity_body.iter().all(|x| x.is_finite());
        if self.stop.0.is_forced() || !walking || !finite || !self.links_ok || self.vacuum_lost {
            return Go2Command::Stop;
        }
        Go2Command::Move(command.velocity_body)
    }
}

impl Backend for Go2Backend {
    fn kind(&self) -> BackendKind {
        BackendKind::Go2
    }

    fn read(&mut self, _time: &TickTime) -> SensorReading {
        let now = Instant::now();
        self.link.drain();
        let cup = self.cup.tick(now);
        let robot_age = self.link.last_good_age(now);
        // Two writers of the state: which robot is this? Down, no walk.
        let sole = !self.link.health_ref().contested(now);
        let robot_link =
            LinkStatus::classify(sole, age_s(robot_age), self.robot_timeout.as_secs_f64());
        self.links_ok = robot_link == LinkStatus::Ok && cup.link == LinkStatus::Ok;
        self.vacuum_lost = cup.held.vacuum_lost;
        let robot = self.link.latest();
        self.status.store(
            (robot_age, robot),
            cup.age,
            cup.held.seq,
            cup.held.vacuum_lost,
        );
        SensorReading {
            u_h: cup.held.u_h,
            f: cup.held.chamber_forces_n,
            fresh: cup.fresh,
            detached: cup.detached(),
            robot_pose: robot.map_or([0.0; 3], |r| {
                [r.position_m[0], r.position_m[1], r.rpy_rad[2]].map(finite_or_zero)
            }),
            sensor_link: cup.link,
            robot_link,
            robot_standing: robot.is_some_and(|r| r.standing()),
            sensor_verdict: cup.held.verdict,
            robot_velocity: robot.map_or([0.0; 3], |r| {
                [
                    r.velocity_m_per_s[0],
                    r.velocity_m_per_s[1],
                    r.yaw_speed_rad_per_s,
                ]
                .map(finite_or_zero)
            }),
            sample_age_s: cup.age.map(|d| d.as_secs_f64()),
            state_age_s: robot_age.map(|d| d.as_secs_f64()),
        }
    }

    fn command(&mut self, command: &RobotCommand) {
        let c = self.go2_command(command);
        self.link.send(c);
    }

    fn reset(&mut self) {
        self.cup.reset();
        self.link.reset();
    }

    fn emergency_stop(&self) -> Arc<dyn EmergencyStop> {
        self.stop.clone()
    }
}
