//! The Go2 backend's links for `GET /api/state` → `hardware`: the DDS
//! link's counters (kept by the link itself) and the robot's last state
//! and the MIGHTY link's figures, stored by the control thread each tick
//! in relaxed atomics (no lock, no allocation).

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

use serde::Serialize;
use tandem_core::protocol::schemars::{self, JsonSchema};

use super::go1_status::SensorLinkReport;
use crate::links::go2::{Go2Health, Go2HealthReport, Go2State};
use crate::links::sensor_gate::GateBoard;
use crate::links::serial_health::SerialHealthReader;

const NONE: u64 = u64::MAX;

/// The robot side of the snapshot.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Go2RobotReport {
    /// The DDS domain.
    pub domain: u16,
    /// The interface DDS uses (`None`: every one).
    pub interface: Option<String>,
    /// The link's counters.
    #[serde(flatten)]
    pub health: Go2HealthReport,
    /// Age of the newest state the loop holds (s).
    pub last_good_age_s: Option<f64>,
    /// Its sport mode byte.
    pub mode: Option<u8>,
    /// Its error code (0: none).
    pub error_code: Option<u32>,
    /// Its body velocity [forward m/s, sideways m/s, yaw rate rad/s].
    pub velocity: Option<[f64; 3]>,
    /// Its pose [x m, y m, yaw rad]: odometry position and IMU yaw.
    pub pose: Option<[f64; 3]>,
    /// It stands still on its feet (mode 0, 1 or 3, not moving): what
    /// leaving shadow and the pre-flight's `robot_mode` ask for.
    pub standing: bool,
}

/// `GET /api/state` → `hardware` with the go2 backend.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Go2HardwareReport {
    /// The Go2 link.
    pub go2: Go2RobotReport,
    /// The MIGHTY link.
    pub sensor: SensorLinkReport,
}

/// Shared between the control thread (writer) and the API (reader).
#[derive(Debug)]
pub struct Go2Status {
    domain: u16,
    interface: Option<String>,
    link: Arc<Go2Health>,
    sensor_path: PathBuf,
    serial: SerialHealthReader,
    gate: Arc<GateBoard>,
    /// age ns, mode, error code, vx, vy, wz, x, y, yaw (f64 bits), standing.
    robot: [AtomicU64; 10],
    sample_age_ns: AtomicU64,
    sample_seq: AtomicU64,
    vacuum_lost: AtomicBool,
}

fn nanos(d: Option<Duration>) -> u64 {
    d.map_or(NONE, |d| u64::try_from(d.as_nanos()).unwrap_or(NONE - 1))
}

// ages far below 2^52 ns
fn secs(ns: u64) -> Option<f64> {
    (ns != NONE).then_some(ns as f64 * 1e-9)
}

impl Go2Status {
    /// A board for these links.
    #[must_use]
    pub fn new(
        (domain, interface): (u16, Option<String>),
        link: Arc<Go2Health>,
        sensor_path: PathBuf,
        serial: SerialHealthReader,
        gate: Arc<GateBoard>,
    ) -> Self {
        Self {
            domain,
            interface,
            link,
            sensor_path,
            serial,
            gate,
            robot: std::array::from_fn(|_| AtomicU64::new(NONE)),
            sample_age_ns: AtomicU64::new(NONE),
            sample_seq: AtomicU64::new(0),
            vacuum_lost: AtomicBool::new(false),
        }
    }

    /// Control thread: this tick's figures.
    pub fn store(
        &self,
        (age, robot): (Option<Duration>, Option<Go2State>),
        sample_age: Option<Duration>,
        sample_seq: u64,
        vacuum_lost: bool,
    ) {
        self.robot[0].store(nanos(age), Ordering::Relaxed);
        if let Some(r) = robot {
            let words = [
                u64::from(r.mode.0),
                u64::from(r.error_code),
                f64::from(r.velocity_m_per_s[0]).to_bits(),
                f64::from(r.velocity_m_per_s[1]).to_bits(),
                f64::from(r.yaw_speed_rad_per_s).to_bits(),
                f64::from(r.position_m[0]).to_bits(),
                f64::from(r.position_m[1]).to_bits(),
                f64::from(r.rpy_rad[2]).to_bits(),
                u64::from(r.standing()),
            ];
            for (slot, w) in self.robot[1..].iter().zip(words) {
                slot.store(w, Ordering::Relaxed);
            }
        }
        self.sample_age_ns
            .store(nanos(sample_age), Ordering::Relaxed);
        self.sample_seq.store(sample_seq, Ordering::Relaxed);
        self.vacuum_lost.store(vacuum_lost, Ordering::Relaxed);
    }

    /// API: a snapshot.
    #[must_use]
    pub fn report(&self) -> Go2HardwareReport {
        let w: [u64; 10] = std::array::from_fn(|i| self.robot[i].load(Ordering::Relaxed));
        let seen = w[1] != NONE;
        let f = |i: usize| f64::from_bits(w[i]);
        Go2HardwareReport {
            go2: Go2RobotReport {
                domain: self.domain,
                interface: self.interface.clone(),
                health: self.link.report(),
                last_good_age_s: secs(w[0]),
                mode: seen.then(|| u8::try_from(w[1]).unwrap_or(u8::MAX)),
                error_code: seen.then(|| u32::try_from(w[2]).unwrap_or(u32::MAX)),
                velocity: seen.then(|| [f(3), f(4), f(5)]),
                pose: seen.then(|| [f(6), f(7), f(8)]),
                standing: seen && w[9] == 1,
            },
            sensor: SensorLinkReport {
                path: self.sensor_path.clone(),
                health: self.serial.health(),
                sample_age_s: secs(self.sample_age_ns.load(Ordering::Relaxed)),
                sample_seq: self.sample_seq.load(Ordering::Relaxed),
                vacuum_lost: self.vacuum_lost.load(Ordering::Relaxed),
                plausibility: self.gate.report(),
            },
        }
    }
}

/// `GET /api/state` → `hardware`: the robot backend's links, whichever it is.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
#[serde(untagged)]
pub enum LinksReport {
    /// The go1 backend's.
    Go1(super::go1_status::HardwareReport),
    /// The go2 backend's.
    Go2(Go2HardwareReport),
    /// The ros2 backend's.
    Ros2(super::ros2_base::Ros2BaseReport),
}
