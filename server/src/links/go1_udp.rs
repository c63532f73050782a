//! The Go1 high-level UDP link (DESIGN §5), driven from the control thread.
//!
//! One non-blocking socket bound to a fixed local port. [`Go1Link::send`]
//! encodes a `HighCmd` on the stack and hands it to the kernel;
//! [`Go1Link::drain`] reads every datagram that has arrived into a fixed
//! buffer, keeps the newest good `HighState` and counts the rest. Nothing
//! here blocks or allocates after [`Go1Link::bind`].
//!
//! A state counts as the live robot only if it comes from the configured
//! robot address *and* port, and is fresh: not byte-identical to one of the
//! recent accepted states ([`Freshness`]; the HighState has no tick of its
//! own). Anything else is counted (`foreign`, `repeated`) and ignored, so a
//! dead robot cannot be impersonated by a replay from another socket, nor
//! kept "alive" by stale bytes (docs/hardware.md).

use std::io::ErrorKind;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use serde::Serialize;
use tandem_core::go1::{
    CrcForm, Freshness, Gait, Go1Error, HIGH_LEVEL_FLAG, HighCmd, HighState, Mode,
};
use tandem_core::protocol::schemars::{self, JsonSchema};
use thiserror::Error;

/// The robot's address on its wired network (DESIGN §5).
pub const DEFAULT_ROBOT_ADDR: SocketAddr =
    SocketAddr::new(IpAddr::V4(Ipv4Addr::new(192, 168, 123, 161)), 8082);
/// The SDK's local port for high-level control.
pub const DEFAULT_LOCAL_PORT: u16 = 8090;
/// Most datagrams one [`Go1Link::drain`] reads: bounds a tick's work if
/// something floods the port (the rest wait for the next tick).
pub const MAX_DATAGRAMS_PER_DRAIN: u32 = 64;
/// Receive buffer: larger than a HighState so an oversized datagram shows
/// as a wrong length rather than being cut to a plausible one.
const RX_BUFFER_BYTES: usize = 2048;

/// What "stop" means on the wire (a setting: DESIGN §5 allows either).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StandCommand {
    /// Mode 0 (idle): the robot stands in its default posture.
    #[default]
    Idle,
    /// Mode 2 (walk, trot) at zero velocity: the robot marks time in place.
    ZeroWalk,
}

impl StandCommand {
    /// The zero-velocity HighCmd of this kind.
    #[must_use]
    pub fn high_cmd(self, level_flag: u8) -> HighCmd {
        match self {
            Self::Idle => HighCmd::stand(level_flag),
            Self::ZeroWalk => HighCmd::walk(0.0, 0.0, 0.0, level_flag),
        }
    }
}

/// Where the link talks to and how.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Go1LinkConfig {
    /// The robot, `--robot` (default 192.168.123.161:8082).
    pub robot_addr: SocketAddr,
    /// Local address to bind (default 0.0.0.0, every interface).
    pub bind_ip: IpAddr,
    /// Local port, `--local-port` (default 8090; 0 picks a free one).
    pub local_port: u16,
    /// `levelFlag` byte, `--level-flag` (0xEE; some non-EDU dogs want 0x00).
    pub level_flag: u8,
    /// What a stop sends.
    pub stand: StandCommand,
}

impl Default for Go1LinkConfig {
    fn default() -> Self {
        Self {
            robot_addr: DEFAULT_ROBOT_ADDR,
            bind_ip: IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            local_port: DEFAULT_LOCAL_PORT,
            level_flag: HIGH_LEVEL_FLAG,
            stand: StandCommand::Idle,
        }
    }
}

/// Why the link could not be set up.
#[derive(Debug, Error)]
pub enum Go1LinkError {
    /// Binding the local port failed (in use, or no permission).
    #[error("binding the Go1 link's UDP socket to {addr}: {source}")]
    Bind {
        /// The local address asked for.
        addr: SocketAddr,
        /// The OS error.
        source: std::io::Error,
    },
    /// Making the socket non-blocking failed.
    #[error("making the Go1 link's UDP socket non-blocking: {0}")]
    NonBlocking(std::io::Error),
    /// Cloning the socket for the emergency sender failed.
    #[error("cloning the Go1 link's UDP socket: {0}")]
    Clone(std::io::Error),
}

/// Sends a pre-encoded zero-velocity HighCmd from any thread, without
/// locks or allocation, on a clone of the link's socket (same local port,
/// so the robot takes it from the client it serves): the panic hook's and
/// the e-stop's path to the robot.
#[derive(Debug)]
pub struct Go1ZeroSender {
    socket: UdpSocket,
    robot_addr: SocketAddr,
    packet: [u8; tandem_core::go1::HIGH_CMD_LEN],
}

impl Go1ZeroSender {
    /// Sends the zero command once; returns whether the kernel took it.
    pub fn send_zero(&self) -> bool {
        self.socket.send_to(&self.packet, self.robot_addr).is_ok()
    }
}

/// The part of a `HighState` the controller and telemetry use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// When the packet was drained (monotonic clock).
    pub received_at: Instant,
    /// The robot's mode byte.
    pub mode: Mode,
    /// Body velocity (forward, sideways, vertical), m/s.
    pub velocity_m_per_s: [f32; 3],
    /// Yaw rate, rad/s.
    pub yaw_speed_rad_per_s: f32,
    /// Odometry position (world frame, drifts), m.
    pub position_m: [f32; 3],
    /// IMU roll, pitch, yaw, rad.
    pub imu_rpy_rad: [f32; 3],
    /// The gait it reports (`gaitType`).
    pub gait: Gait,
    /// Body height, m.
    pub body_height_m: f32,
    /// Foot forces FR, FL, RR, RL (`footForce`, the sensors' raw units).
    pub foot_force: [i16; 4],
    /// Battery state of charge, percent (`bms.SOC`).
    pub battery_percent: u8,
    /// Which CRC form the robot used.
    pub crc_form: CrcForm,
}

impl RobotState {
    fn from_high_state(state: &HighState, crc_form: CrcForm, received_at: Instant) -> Self {
        Self {
            received_at,
            mode: state.mode,
            velocity_m_per_s: state.velocity_m_per_s,
            yaw_speed_rad_per_s: state.yaw_speed_rad_per_s,
            position_m: state.position_m,
            imu_rpy_rad: state.imu.rpy_rad,
            gait: state.gait,
            body_height_m: state.body_height_m,
            foot_force: state.foot_force,
            battery_percent: state.bms.soc_percent,
            crc_form,
        }
    }
}

/// Link health: counters since bind and the age of the last good state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, JsonSchema)]
#[schemars(crate = "schemars")]
pub struct Go1Health {
    /// HighCmd datagrams handed to the kernel.
    pub sent: u64,
    /// Sends the kernel refused (would block, unreachable network, …).
    pub send_errors: u64,
    /// Datagrams received from the robot's address and port.
    pub received: u64,
    /// Of those, good and fresh HighStates: the live robot.
    pub good: u64,
    /// Of those, a bad CRC (both forms checked): counted and ignored.
    pub crc_errors: u64,
    /// Of those, not 1087 bytes long.
    pub bad_length: u64,
    /// Of those, not starting `FE EF`.
    pub bad_head: u64,
    /// Datagrams from any other address or port: ignored.
    pub foreign: u64,
    /// Good HighStates byte-identical to one of the recent accepted ones (a
    /// replay, a duplicate, a frozen robot): ignored, not counted as live.
    pub repeated: u64,
    /// Receive errors other than "nothing more to read".
    pub recv_errors: u64,
    /// Seconds since the last good HighState; `None` before the first.
    pub last_good_age_s: Option<f64>,
}

/// What one [`Go1Link::drain`] read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DrainReport {
    /// Datagrams read.
    pub datagrams: u32,
    /// Good HighStates among them.
    pub good: u32,
}

/// The link: a socket, fixed buffers, the latest state and the counters.
#[derive(Debug)]
pub struct Go1Link {
    socket: UdpSocket,
    robot_addr: SocketAddr,
    level_flag: u8,
    stand: StandCommand,
    rx: Box<[u8; RX_BUFFER_BYTES]>,
    latest: Option<RobotState>,
    last_sent: Option<HighCmd>,
    health: Go1Health,
    fresh: Box<Freshness>,
}

impl Go1Link {
    /// Binds the local port and makes the socket non-blocking.
    ///
    /// # Errors
    /// [`Go1LinkError`] if the port cannot be bound.
    pub fn bind(config: &Go1LinkConfig) -> Result<Self, Go1LinkError> {
        let addr = SocketAddr::new(config.bind_ip, config.local_port);
        let socket = UdpSocket::bind(addr).map_err(|source| Go1LinkError::Bind { addr, source })?;
        socket
            .set_nonblocking(true)
            .map_err(Go1LinkError::NonBlocking)?;
        Ok(Self {
            socket,
            robot_addr: config.robot_addr,
            level_flag: config.level_flag,
            stand: config.stand,
            rx: Box::new([0; RX_BUFFER_BYTES]),
            latest: None,
            last_sent: None,
            health: Go1Health::default(),
            fresh: Box::default(),
        })
    }

    /// The bound local address (useful with port 0).
    ///
    /// # Errors
    /// The OS error, if the socket cannot say.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The robot's address.
    #[must_use]
    pub fn robot_addr(&self) -> SocketAddr {
        self.robot_addr
    }

    /// The configured `levelFlag`, for building commands.
    #[must_use]
    pub fn level_flag(&self) -> u8 {
        self.level_flag
    }

    /// The configured stop command (zero velocity).
    #[must_use]
    pub fn stand_cmd(&self) -> HighCmd {
        self.stand.high_cmd(self.level_flag)
    }

    /// A sender of the stop command for other threads.
    ///
    /// # Errors
    /// [`Go1LinkError::Clone`].
    pub fn zero_sender(&self) -> Result<Go1ZeroSender, Go1LinkError> {
        Ok(Go1ZeroSender {
            socket: self.socket.try_clone().map_err(Go1LinkError::Clone)?,
            robot_addr: self.robot_addr,
            packet: self.stand_cmd().encode(),
        })
    }

    /// Sends one HighCmd. Returns whether the kernel took it; a refusal is
    /// counted in [`Go1Health::send_errors`] and never blocks.
    pub fn send(&mut self, cmd: &HighCmd) -> bool {
        let packet = cmd.encode();
        match self.socket.send_to(&packet, self.robot_addr) {
            Ok(n) if n == packet.len() => {
                self.health.sent += 1;
                self.last_sent = Some(*cmd);
                true
            }
            Ok(_) | Err(_) => {
                self.health.send_errors += 1;
                false
            }
        }
    }

    /// Reads every datagram that has arrived (up to
    /// [`MAX_DATAGRAMS_PER_DRAIN`]), keeping the newest good HighState.
    /// Only the robot's address and port are heard, and only fresh states
    /// count; bad packets are counted and ignored; `now` stamps the good ones.
    pub fn drain(&mut self, now: Instant) -> DrainReport {
        let mut report = DrainReport::default();
        while report.datagrams < MAX_DATAGRAMS_PER_DRAIN {
            let (len, from) = match self.socket.recv_from(&mut self.rx[..]) {
                Ok(got) => got,
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                Err(_) => {
                    // e.g. ECONNREFUSED from an ICMP error: nothing to read.
                    self.health.recv_errors += 1;
                    break;
                }
            };
            report.datagrams += 1;
            if from != self.robot_addr {
                self.health.foreign += 1;
                continue;
            }
            self.health.received += 1;
            match HighState::decode_with_fingerprint(&self.rx[..len]) {
                Ok((_, _, fingerprint)) if !self.fresh.admit(fingerprint) => {
                    self.health.repeated += 1;
                }
                Ok((state, form, _)) => {
                    self.health.good += 1;
                    report.good += 1;
                    self.latest = Some(RobotState::from_high_state(&state, form, now));
                }
                Err(Go1Error::BadCrc { .. }) => self.health.crc_errors += 1,
                Err(Go1Error::WrongLength { .. }) => self.health.bad_length += 1,
                Err(Go1Error::BadHead { .. }) => self.health.bad_head += 1,
            }
        }
        report
    }

    /// The newest good state, if any arrived.
    #[must_use]
    pub fn latest(&self) -> Option<&RobotState> {
        self.latest.as_ref()
    }

    /// The last command the kernel took.
    #[must_use]
    pub fn last_sent(&self) -> Option<&HighCmd> {
        self.last_sent.as_ref()
    }

    /// Time since the last good HighState; `None` before the first.
    #[must_use]
    pub fn last_good_age(&self, now: Instant) -> Option<Duration> {
        self.latest
            .map(|s| now.saturating_duration_since(s.received_at))
    }

    /// The counters and the last good state's age at `now`.
    #[must_use]
    pub fn health(&self, now: Instant) -> Go1Health {
        Go1Health {
            last_good_age_s: self.last_good_age(now).map(|d| d.as_secs_f64()),
            ..self.health
        }
    }
}
