//! The hardware links' health for `GET /api/state`: the control thread
//! stores the Go1 link's counters and the held sample's age in relaxed
//! atomics every tick (no lock, no allocation); the API reads a snapshot.
//! Each figure is exact; a snapshot may mix two adjacent ticks.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicU64, Ordering};
use std::time::Duration;

use serde::Serialize;
use tandem_core::go1::CrcForm;
use tandem_core::protocol::schemars::{self, JsonSchema};

use crate::links::go1_udp::{Go1Health, RobotState};
use crate::links::sensor_gate::{GateBoard, PlausibilityReport};
use crate::links::serial_health::{SerialHealth, SerialHealthReader};

const NONE: u64 = u64::MAX;

/// Shared between the control thread (writer) and the API (reader).
#[derive(Debug)]
pub struct HardwareStatus {
    robot_addr: SocketAddr,
    local_addr: Option<SocketAddr>,
    sensor_path: PathBuf,
    serial: SerialHealthReader,
    gate: Arc<GateBoard>,
    go1: [AtomicU64; 10],
    last_good_age_ns: AtomicU64,
    robot_mode: AtomicU8,
    robot_velocity_bits: [AtomicU64; 3],
    robot_body: RobotBodyBoard,
    sample_age_ns: AtomicU64,
    sample_seq: AtomicU64,
    vacuum_lost: AtomicBool,
}

/// The robot side of the snapshot.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct RobotLinkReport {
    /// The robot's address.
    pub addr: SocketAddr,
    /// The local socket.
    pub local_addr: Option<SocketAddr>,
    /// The link's counters and the last good state's age.
    #[serde(flatten)]
    pub health: Go1Health,
    /// The robot's mode byte in its last good state.
    pub mode: Option<u8>,
    /// Its body velocity [forward m/s, sideways m/s, yaw rate rad/s].
    pub velocity: Option<[f64; 3]>,
    /// Its pose [x m, y m, yaw rad]: the odometry's position (world
    /// frame, drifts) and the IMU's yaw.
    pub pose: Option<[f64; 3]>,
    /// The IMU's roll, pitch, yaw, rad.
    pub rpy: Option<[f64; 3]>,
    /// Body height, m.
    pub body_height_m: Option<f64>,
    /// The gait byte it reports (`gaitType`: 0 idle, 1 trot, …).
    pub gait: Option<u8>,
    /// Battery state of charge, percent.
    pub battery_percent: Option<u8>,
    /// Foot forces FR, FL, RR, RL, the sensors' raw units.
    pub foot_force: Option<[i16; 4]>,
    /// Which feet are on the ground (a raw force above
    /// `tandem_core::go1::FOOT_CONTACT_MIN_RAW`).
    pub foot_contact: Option<[bool; 4]>,
    /// The CRC form of its last good state.
    pub crc_form: Option<CrcReport>,
}

/// The CRC form a state carried (DESIGN §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
#[serde(rename_all = "lowercase")]
pub enum CrcReport {
    /// The CRC as computed.
    Plain,
    /// `ror32(crc ^ 0xEDCAB9DE, 8)`, what a Go1's firmware sends.
    Encrypted,
}

/// The body side of the last good state, as the API reads it.
#[derive(Debug, Clone, Copy)]
struct RobotBody {
    pose: [f64; 3],
    rpy: [f64; 3],
    body_height_m: f64,
    gait: u8,
    battery_percent: u8,
    foot_force: [i16; 4],
    crc_form: CrcReport,
}

/// The body side of the last good HighState, in relaxed atomics: the
/// control thread writes it each tick without a lock, the API reads it.
#[derive(Debug)]
struct RobotBodyBoard {
    /// x, y, yaw, roll, pitch, body height: f64 bits.
    float_bits: [AtomicU64; 6],
    gait: AtomicU8,
    battery_percent: AtomicU8,
    /// The four raw foot forces, 16 bits each.
    foot_force: AtomicU64,
    crc_encrypted: AtomicBool,
}

impl RobotBodyBoard {
    fn new() -> Self {
        Self {
            float_bits: std::array::from_fn(|_| AtomicU64::new(0)),
            gait: AtomicU8::new(0),
            battery_percent: AtomicU8::new(0),
            foot_force: AtomicU64::new(0),
            crc_encrypted: AtomicBool::new(false),
        }
    }

    fn store(&self, r: &RobotState) {
        let [roll, pitch, yaw] = r.imu_rpy_rad;
        let floats = [
            r.position_m[0],
            r.position_m[1],
            yaw,
            roll,
            pitch,
            r.body_height_m,
        ];
        for (slot, x) in self.float_bits.iter().zip(floats) {
            slot.store(f64::from(x).to_bits(), Ordering::Relaxed);
        }
        self.gait.store(r.gait.0, Ordering::Relaxed);
        self.battery_percent
            .store(r.battery_percent, Ordering::Relaxed);
        let packed = r.foot_force.iter().enumerate().fold(0u64, |acc, (i, &f)| {
            acc | (u64::from(f.cast_unsigned()) << (16 * i))
        });
        self.foot_force.store(packed, Ordering::Relaxed);
        self.crc_encrypted
            .store(r.crc_form == CrcForm::Encrypted, Ordering::Relaxed);
    }

    fn load(&self) -> RobotBody {
        let x: [f64; 6] =
            std::array::from_fn(|i| f64::from_bits(self.float_bits[i].load(Ordering::Relaxed)));
        let packed = self.foot_force.load(Ordering::Relaxed);
        // Each 16-bit lane holds one i16 as stored.
        #[allow(clippy::cast_possible_truncation)]
        let foot_force = std::array::from_fn(|i| ((packed >> (16 * i)) as u16).cast_signed());
        RobotBody {
            pose: [x[0], x[1], x[2]],
            rpy: [x[3], x[4], x[2]],
            body_height_m: x[5],
            gait: self.gait.load(Ordering::Relaxed),
            battery_percent: self.battery_percent.load(Ordering::Relaxed),
            foot_force,
            crc_form: if self.crc_encrypted.load(Ordering::Relaxed) {
                CrcReport::Encrypted
            } else {
                CrcReport::Plain
            },
        }
    }
}

/// The sensor side of the snapshot.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct SensorLinkReport {
    /// The serial port.
    pub path: PathBuf,
    /// The reader thread's counters.
    #[serde(flatten)]
    pub health: SerialHealth,
    /// Age of the sample the loop holds (s); `None` before the first.
    pub sample_age_s: Option<f64>,
    /// Its sequence number.
    pub sample_seq: u64,
    /// It says the vacuum is lost.
    pub vacuum_lost: bool,
    /// The plausibility gate's counters (DESIGN §8).
    pub plausibility: PlausibilityReport,
}

/// `GET /api/state` → `hardware`.
#[derive(Debug, Clone, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct HardwareReport {
    /// The Go1 link.
    pub robot: RobotLinkReport,
    /// The MIGHTY link.
    pub sensor: SensorLinkReport,
}

fn nanos(d: Option<Duration>) -> u64 {
    d.map_or(NONE, |d| u64::try_from(d.as_nanos()).unwrap_or(NONE - 1))
}

// ages far below 2^52 ns
fn secs(ns: u64) -> Option<f64> {
    (ns != NONE).then_some(ns as f64 * 1e-9)
}

impl HardwareStatus {
    /// A board for these links.
    #[must_use]
    pub fn new(
        robot_addr: SocketAddr,
        local_addr: Option<SocketAddr>,
        sensor_path: PathBuf,
        serial: SerialHealthReader,
        gate: Arc<GateBoard>,
    ) -> Self {
        Self {
            robot_addr,
            local_addr,
            sensor_path,
            serial,
            gate,
            go1: std::array::from_fn(|_| AtomicU64::new(0)),
            last_good_age_ns: AtomicU64::new(NONE),
            robot_mode: AtomicU8::new(0),
            robot_velocity_bits: std::array::from_fn(|_| AtomicU64::new(NONE)),
            robot_body: RobotBodyBoard::new(),
            sample_age_ns: AtomicU64::new(NONE),
            sample_seq: AtomicU64::new(0),
            vacuum_lost: AtomicBool::new(false),
        }
    }

    /// Control thread: this tick's figures.
    pub fn store(
        &self,
        health: &Go1Health,
        last_good_age: Option<Duration>,
        robot: Option<&RobotState>,
        sample_age: Option<Duration>,
        sample_seq: u64,
        vacuum_lost: bool,
    ) {
        let h = health;
        let counters = [
            h.sent,
            h.send_errors,
            h.received,
            h.good,
            h.crc_errors,
            h.bad_length,
            h.bad_head,
            h.foreign,
            h.recv_errors,
            h.repeated,
        ];
        for (slot, v) in self.go1.iter().zip(counters) {
            slot.store(v, Ordering::Relaxed);
        }
        self.last_good_age_ns
            .store(nanos(last_good_age), Ordering::Relaxed);
        if let Some(r) = robot {
            self.robot_mode.store(r.mode.0, Ordering::Relaxed);
            let v = [
                r.velocity_m_per_s[0],
                r.velocity_m_per_s[1],
                r.yaw_speed_rad_per_s,
            ];
            self.robot_body.store(r);
            // Velocity last: its first store is what says a state was seen.
            for (slot, x) in self.robot_velocity_bits.iter().zip(v) {
                slot.store(f64::from(x).to_bits(), Ordering::Relaxed);
            }
        }
        self.sample_age_ns
            .store(nanos(sample_age), Ordering::Relaxed);
        self.sample_seq.store(sample_seq, Ordering::Relaxed);
        self.vacuum_lost.store(vacuum_lost, Ordering::Relaxed);
    }

    /// API: a snapshot.
    #[must_use]
    pub fn report(&self) -> HardwareReport {
        let g: [u64; 10] = std::array::from_fn(|i| self.go1[i].load(Ordering::Relaxed));
        let velocity_bits: [u64; 3] =
            std::array::from_fn(|i| self.robot_velocity_bits[i].load(Ordering::Relaxed));
        let have_state = velocity_bits[0] != NONE;
        let body = self.robot_body.load();
        HardwareReport {
            robot: RobotLinkReport {
                addr: self.robot_addr,
                local_addr: self.local_addr,
                health: Go1Health {
                    sent: g[0],
                    send_errors: g[1],
                    received: g[2],
                    good: g[3],
                    crc_errors: g[4],
                    bad_length: g[5],
                    bad_head: g[6],
                    foreign: g[7],
                    recv_errors: g[8],
                    repeated: g[9],
                    last_good_age_s: secs(self.last_good_age_ns.load(Ordering::Relaxed)),
                },
                mode: have_state.then(|| self.robot_mode.load(Ordering::Relaxed)),
                velocity: have_state.then(|| velocity_bits.map(f64::from_bits)),
                pose: have_state.then_some(body.pose),
                rpy: have_state.then_some(body.rpy),
                body_height_m: have_state.then_some(body.body_height_m),
                gait: have_state.then_some(body.gait),
                battery_percent: have_state.then_some(body.battery_percent),
                foot_force: have_state.then_some(body.foot_force),
                foot_contact: have_state.then(|| tandem_core::go1::foot_contact(body.foot_force)),
                crc_form: have_state.then_some(body.crc_form),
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
