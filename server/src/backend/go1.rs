//! The hardware backend: the Unitree Go1 over its high-level UDP protocol
//! (DESIGN §5) and the MIGHTY cup over its serial port (DESIGN §4).
//!
//! Per tick, on the control thread: `read` drains every HighState that has
//! arrived, takes the latest MIGHTY sample from the reader thread's seqlock,
//! and classifies both links against their timeouts (100 ms of no good
//! HighState, 300 ms of no sample); `command` encodes one HighCmd on the
//! stack and sends it (non-blocking). The safety rules live in the one
//! fault policy (`tandem_core::control::fault_policy`): a stale or dead
//! link halts at once, a lost vacuum latches `detached`. Every sample
//! carries the plausibility gate's verdict from the reader thread (DESIGN
//! §8): the supervisor holds zero on a rejected one and halts on a run of
//! them (`SensorImplausible`). This backend adds
//! one belt-and-braces rule of its own: it never sends a walking command
//! while a link it reported is not ok, or while the vacuum is lost.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use tandem_core::control::{DriveMode, LinkStatus, RobotCommand};
use tandem_core::go1::HighCmd;

use super::cup_side::{CupError, CupSide};
use super::go1_status::HardwareStatus;
use super::{Backend, BackendKind, EmergencyStop, SensorReading, TickTime};
use crate::config::Go1Settings;
use crate::links::go1_udp::{Go1Link, Go1LinkConfig, Go1LinkError, Go1ZeroSender};
use crate::links::pressure_recorder::PressureRecorder;

/// Why the hardware backend could not start.
#[derive(Debug, thiserror::Error)]
pub enum Go1BackendError {
    /// The cup's calibration file or serial port.
    #[error(transparent)]
    Cup(#[from] CupError),
    /// The UDP socket.
    #[error(transparent)]
    Link(#[from] Go1LinkError),
}

/// The panic hook's and e-stop's path to the robot: a flag the backend
/// obeys from its next command on, and a zero HighCmd sent right away on
/// a clone of the link's socket.
#[derive(Debug)]
struct Go1Stop {
    zero: Go1ZeroSender,
    forced: AtomicBool,
}

impl EmergencyStop for Go1Stop {
    fn command_zero(&self) {
        self.forced.store(true, Ordering::SeqCst);
        // Best effort: the control thread keeps sending zero as well.
        let _ = self.zero.send_zero();
    }
}

/// What the API keeps of the hardware backend.
#[derive(Debug, Clone)]
pub struct HardwareHandle {
    /// Link health for `GET /api/state`.
    pub status: Arc<HardwareStatus>,
    /// Raw pressures for `POST /api/calibration/record` and the live
    /// pre-flight's bias check.
    pub recorder: Arc<PressureRecorder>,
    /// The calibration file loaded at start (`None`: the authors'
    /// constants): the live pre-flight checks it again.
    pub calibration: Option<std::path::PathBuf>,
    /// The stand command's mode byte: what the robot should report while
    /// the loop is stopped.
    pub stand_mode: u8,
    /// The `levelFlag` the loop sends.
    pub level_flag: u8,
}

/// The Go1 + MIGHTY backend.
#[derive(Debug)]
pub struct Go1Backend {
    link: Go1Link,
    // Owns the reader thread: dropped (and joined) with the backend.
    cup: CupSide,
    robot_timeout: Duration,
    /// The links as the last `read` reported them.
    links_ok: bool,
    vacuum_lost: bool,
    stop: Arc<Go1Stop>,
    status: Arc<HardwareStatus>,
}

/// A HighState's f32 as telemetry carries it: no NaN on the wire.
fn finite_or_zero(x: f32) -> f64 {
    if x.is_finite() { f64::from(x) } else { 0.0 }
}

fn age_s(age: Option<Duration>) -> f64 {
    age.map_or(f64::INFINITY, |d| d.as_secs_f64())
}

impl Go1Backend {
    /// Loads the calibration, binds the UDP port, opens the serial port and
    /// starts its reader thread.
    ///
    /// # Errors
    /// [`Go1BackendError`] naming the file, socket or port.
    pub fn open(settings: &Go1Settings) -> Result<(Self, HardwareHandle), Go1BackendError> {
        let link = Go1Link::bind(&Go1LinkConfig {
            robot_addr: settings.robot_addr,
            local_port: settings.local_port,
            level_flag: settings.level_flag,
            stand: settings.stand,
            ..Go1LinkConfig::default()
        })?;
        let cup = CupSide::open(
            settings.sensor.as_deref(),
            settings.calibration.as_deref(),
            settings.plausibility,
            settings.sensor_timeout_s,
        )?;
        let sensor = cup.link();
        let stop = Arc::new(Go1Stop {
            zero: link.zero_sender()?,
            forced: AtomicBool::new(false),
        });
        let status = Arc::new(HardwareStatus::new(
            settings.robot_addr,
            link.local_addr().ok(),
            sensor.path().to_owned(),
            sensor.health_reader(),
            sensor.gate_board(),
        ));
        let handle = HardwareHandle {
            status: Arc::clone(&status),
            recorder: sensor.recorder(),
            calibration: settings.calibration.clone(),
            stand_mode: link.stand_cmd().mode.0,
            level_flag: settings.level_flag,
        };
        let backend = Self {
            cup,
            link,
            robot_timeout: Duration::from_secs_f64(settings.robot_timeout_s),
            links_ok: false,
            vacuum_lost: false,
            stop,
            status,
        };
        Ok((backend, handle))
    }

    /// The HighCmd for a tick's command, after this backend's own rule.
    fn high_cmd(&self, command: &RobotCommand) -> HighCmd {
        let forced = self.stop.forced.load(Ordering::Relaxed);
        let walking = command.drive == DriveMode::Walk;
        // The supervisor never outputs a non-finite velocity (DESIGN §8);
        // should one get here anyway, the robot stands.
        let finite = command.velocity_body.iter().all(|x| x.is_finite());
        if forced || !walking || !finite || !self.links_ok || self.vacuum_lost {
            return self.link.stand_cmd();
        }
        // f32 is the wire's type
        let [vx, vy, wz] = command.velocity_body.map(|x| x as f32);
        HighCmd::walk(vx, vy, wz, self.link.level_flag())
    }
}

impl Backend for Go1Backend {
    fn kind(&self) -> BackendKind {
        BackendKind::Go1
    }

    fn read(&mut self, _time: &TickTime) -> SensorReading {
        let now = Instant::now();
        self.link.drain(now);
        let cup = self.cup.tick(now);
        let robot_age = self.link.last_good_age(now);
        let robot_link =
            LinkStatus::classify(true, age_s(robot_age), self.robot_timeout.as_secs_f64());
        self.links_ok = robot_link == LinkStatus::Ok && cup.link == LinkStatus::Ok;
        self.vacuum_lost = cup.held.vacuum_lost;
        let robot = self.link.latest();
        // Telemetry carries no NaN: a HighState's non-finite pose reads 0.
        let robot_pose = robot.map_or([0.0; 3], |r| {
            [r.position_m[0], r.position_m[1], r.imu_rpy_rad[2]].map(finite_or_zero)
        });
        self.status.store(
            &self.link.health(now),
            robot_age,
            robot,
            cup.age,
            cup.held.seq,
            cup.held.vacuum_lost,
        );
        SensorReading {
            u_h: cup.held.u_h,
            f: cup.held.chamber_forces_n,
            fresh: cup.fresh,
            // A lost vacuum latches only once the gate accepted the sample
            // that says so (one corrupted p_v must not latch); meanwhile a
            // rejected sample holds zero, and `high_cmd` stands.
            detached: cup.detached(),
            robot_pose,
            sensor_link: cup.link,
            robot_link,
            robot_standing: robot
                .is_some_and(|r| r.mode.standing(r.velocity_m_per_s, r.yaw_speed_rad_per_s)),
            sensor_verdict: cup.held.verdict,
            robot_velocity: robot.map_or([0.0; 3], |r| {
                let [vx, vy, _] = r.velocity_m_per_s;
                [vx, vy, r.yaw_speed_rad_per_s].map(finite_or_zero)
            }),
            sample_age_s: cup.age.map(|d| d.as_secs_f64()),
            state_age_s: robot_age.map(|d| d.as_secs_f64()),
        }
    }

    fn command(&mut self, command: &RobotCommand) {
        let cmd = self.high_cmd(command);
        // A refused send is counted in the link's health; the next tick
        // sends again, and a robot that hears nothing stands within ~1 s.
        self.link.send(&cmd);
    }

    fn reset(&mut self) {
        // Re-check the links from scratch: the next read classifies them
        // anew, and a sample still saying "vacuum lost" latches again.
        self.cup.reset();
    }

    fn emergency_stop(&self) -> Arc<dyn EmergencyStop> {
        self.stop.clone()
    }
}
