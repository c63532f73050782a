//! `--backend ros2`: a ROS 2 mobile base ([`crate::links::ros2_base`]) and
//! the MIGHTY cup over its serial port. The tick is the Go2 backend's:
//! `read` drains the odometry the link's thread took and the latest MIGHTY
//! sample and classifies both links against their timeouts (no fresh
//! odometry for 100 ms, no sample for 300 ms); `command` pushes one
//! command into the link's ring. The same belt-and-braces rule: no walk
//! while a link it reported is not ok, the vacuum is lost, a stop was
//! forced or a velocity is not finite. The base's stop is a zero Twist,
//! sent by the link on entering it and repeated.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;
use tandem_core::control::{DriveMode, LinkStatus, RobotCommand};
use tandem_core::protocol::schemars::{self, JsonSchema};

use super::cup_side::{CupError, CupSide};
use super::go1_status::SensorLinkReport;
use super::{Backend, BackendKind, EmergencyStop, SensorReading, TickTime};
use crate::config::{ConfigError, Ros2BaseSettings};
use crate::links::ros2_base::{
    BaseHealth, BaseHealthReport, BaseLink, BaseLinkConfig, BaseLinkError, BaseState, LinkCommand,
};
use crate::links::sensor_gate::GateBoard;
use crate::links::serial_health::SerialHealthReader;

/// Below this speed (m/s, rad/s) the base counts as standing still.
const STILL: f64 = 0.05;

/// Why the backend could not start.
#[derive(Debug, thiserror::Error)]
pub enum Ros2BaseError {
    /// The cup's calibration file or serial port.
    #[error(transparent)]
    Cup(#[from] CupError),
    /// A topic.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// DDS.
    #[error(transparent)]
    Link(#[from] BaseLinkError),
}

/// `GET /api/state` → `hardware` with the ros2 backend.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Ros2BaseReport {
    /// The base link.
    pub base: BaseLinkReport,
    /// The MIGHTY link.
    pub sensor: SensorLinkReport,
}

/// The base side.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct BaseLinkReport {
    /// The DDS domain.
    pub domain: u16,
    /// The command topic (ROS 2 name).
    pub cmd_vel: String,
    /// The odometry topic (ROS 2 name).
    pub odom: String,
    /// The link's counters.
    #[serde(flatten)]
    pub health: BaseHealthReport,
    /// Age of the newest odometry (s).
    pub last_good_age_s: Option<f64>,
    /// Its pose [x m, y m, yaw rad].
    pub pose: Option<[f64; 3]>,
    /// Its body velocity [v_x, v_y, ω].
    pub velocity: Option<[f64; 3]>,
}

/// What the API reads: settled figures, stored by the control thread.
#[derive(Debug)]
pub struct Ros2BaseStatus {
    domain: u16,
    topics: (String, String),
    link: Arc<BaseHealth>,
    sensor_path: PathBuf,
    serial: SerialHealthReader,
    gate: Arc<GateBoard>,
    words: [std::sync::atomic::AtomicU64; 10],
}

const NONE: u64 = u64::MAX;

impl Ros2BaseStatus {
    fn store(
        &self,
        age: Option<Duration>,
        s: Option<BaseState>,
        sample: (Option<Duration>, u64, bool),
    ) {
        let ns = |d: Option<Duration>| {
            d.map_or(NONE, |d| u64::try_from(d.as_nanos()).unwrap_or(NONE - 1))
        };
        let w = &self.words;
        w[0].store(ns(age), Ordering::Relaxed);
        if let Some(s) = s {
            let v = [
                s.position_m[0],
                s.position_m[1],
                s.yaw_rad,
                s.velocity[0],
                s.velocity[1],
                s.velocity[2],
            ];
            for (slot, x) in w[1..7].iter().zip(v) {
                slot.store(x.to_bits(), Ordering::Relaxed);
            }
        }
        w[7].store(ns(sample.0), Ordering::Relaxed);
        w[8].store(sample.1, Ordering::Relaxed);
        w[9].store(u64::from(sample.2), Ordering::Relaxed);
    }

    /// A snapshot.
    #[must_use]
    pub fn report(&self) -> Ros2BaseReport {
        let w: [u64; 10] = std::array::from_fn(|i| self.words[i].load(Ordering::Relaxed));
        // ages far below 2^52 ns
        let secs = |ns: u64| (ns != NONE).then_some(ns as f64 * 1e-9);
        let f = |i: usize| f64::from_bits(w[i]);
        let seen = w[1] != NONE;
        Ros2BaseReport {
            base: BaseLinkReport {
                domain: self.domain,
                cmd_vel: self.topics.0.clone(),
                odom: self.topics.1.clone(),
                health: self.link.report(),
                last_good_age_s: secs(w[0]),
                pose: seen.then(|| [f(1), f(2), f(3)]),
                velocity: seen.then(|| [f(4), f(5), f(6)]),
            },
            sensor: SensorLinkReport {
                path: self.sensor_path.clone(),
                health: self.serial.health(),
                sample_age_s: secs(w[7]),
                sample_seq: w[8],
                vacuum_lost: w[9] == 1,
                plausibility: self.gate.report(),
            },
        }
    }
}

/// What the API keeps of the backend.
#[derive(Debug, Clone)]
pub struct Ros2BaseHandle {
    /// Link health for `GET /api/state`.
    pub status: Arc<Ros2BaseStatus>,
}

#[derive(Debug)]
struct BaseStop(Arc<AtomicBool>);

impl EmergencyStop for BaseStop {
    fn command_zero(&self) {
        self.0.store(true, Ordering::SeqCst);
        // The link's thread sends a zero Twist within a poll; the hook
        // exits the process next, so give it the time to leave.
        std::thread::sleep(Duration::from_millis(30));
    }
}

/// The ROS 2 base + MIGHTY backend.
#[derive(Debug)]
pub struct Ros2BaseBackend {
    link: BaseLink,
    cup: CupSide,
    robot_timeout: Duration,
    links_ok: bool,
    vacuum_lost: bool,
    stop: Arc<BaseStop>,
    status: Arc<Ros2BaseStatus>,
}

fn age_s(age: Option<Duration>) -> f64 {
    age.map_or(f64::INFINITY, |d| d.as_secs_f64())
}

impl Ros2BaseBackend {
    /// Loads the calibration, opens the serial port and the DDS link on
    /// `domain` (`[ros2] domain`).
    ///
    /// # Errors
    /// [`Ros2BaseError`] naming the file, topic, DDS entity or port.
    pub fn open(
        settings: &Ros2BaseSettings,
        domain: u16,
    ) -> Result<(Self, Ros2BaseHandle), Ros2BaseError> {
        let (cmd_vel, odom) = settings.dds_topics()?;
        let cup = CupSide::open(
            settings.sensor.as_deref(),
            settings.calibration.as_deref(),
            settings.plausibility,
            settings.sensor_timeout_s,
        )?;
        let sensor = cup.link();
        let link = BaseLink::open(&BaseLinkConfig {
            domain,
            cmd_vel,
            odom,
        })?;
        let status = Arc::new(Ros2BaseStatus {
            domain,
            topics: (settings.cmd_vel.clone(), settings.odom.clone()),
            link: link.health(),
            sensor_path: sensor.path().to_owned(),
            serial: sensor.health_reader(),
            gate: sensor.gate_board(),
            words: std::array::from_fn(|_| std::sync::atomic::AtomicU64::new(NONE)),
        });
        let backend = Self {
            stop: Arc::new(BaseStop(link.force_flag())),
            cup,
            link,
            robot_timeout: Duration::from_secs_f64(settings.robot_timeout_s),
            links_ok: false,
            vacuum_lost: false,
            status: Arc::clone(&status),
        };
        Ok((backend, Ros2BaseHandle { status }))
    }
}

impl Backend for Ros2BaseBackend {
    fn kind(&self) -> BackendKind {
        BackendKind::Ros2
    }

    fn read(&mut self, _time: &TickTime) -> SensorReading {
        let now = Instant::now();
        self.link.drain();
        let cup = self.cup.tick(now);
        let robot_age = self.link.last_good_age(now);
        // Two writers of the odometry: which base is this? Down, no walk.
        let sole = !self.link.health_ref().contested(now);
        let robot_link =
            LinkStatus::classify(sole, age_s(robot_age), self.robot_timeout.as_secs_f64());
        self.links_ok = robot_link == LinkStatus::Ok && cup.link == LinkStatus::Ok;
        self.vacuum_lost = cup.held.vacuum_lost;
        let base = self.link.latest();
        self.status.store(
            robot_age,
            base,
            (cup.age, cup.held.seq, cup.held.vacuum_lost),
        );
        SensorReading {
            u_h: cup.held.u_h,
            f: cup.held.chamber_forces_n,
            fresh: cup.fresh,
            detached: cup.detached(),
            robot_pose: base.map_or([0.0; 3], |b| [b.position_m[0], b.position_m[1], b.yaw_rad]),
            sensor_link: cup.link,
            robot_link,
            robot_standing: base.is_some_and(|b| {
                b.velocity[0].hypot(b.velocity[1]) <= STILL && b.velocity[2].abs() <= STILL
            }),
            sensor_verdict: cup.held.verdict,
            robot_velocity: base.map_or([0.0; 3], |b| b.velocity),
            sample_age_s: cup.age.map(|d| d.as_secs_f64()),
            state_age_s: robot_age.map(|d| d.as_secs_f64()),
        }
    }

    fn command(&mut self, command: &RobotCommand) {
        let walking = command.drive == DriveMode::Walk;
        let finite = command.velocity_body.iter().all(|x| x.is_finite());
        let forced = self.stop.0.load(Ordering::Relaxed);
        let c = if forced || !walking || !finite || !self.links_ok || self.vacuum_lost {
            LinkCommand::Stop
        } else {
            LinkCommand::Move(command.velocity_body)
        };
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
