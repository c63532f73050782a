//! The MIGHTY cup's serial link (DESIGN §4): a named reader thread that
//! frames the Teensy's `p3,p4,p5,p1,p2` lines, parses them, converts them
//! through the calibration and the wrench map, and publishes the latest
//! sample lock-free for the control thread.
//!
//! The port is a USB CDC device (`/dev/ttyACM*`, 115200 8N1) or, for the
//! stand-in cup, a pseudo-terminal slave: both are ttys and open the same
//! way. A malformed line is counted and dropped, never half-used; after a
//! read error the thread reopens the port and drops the first fragment.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serialport::{ClearBuffer, DataBits, FlowControl, Parity, SerialPort, StopBits, TTYPort};
use tandem_core::mighty::plausibility::{
    PlausibilityConfig, PlausibilityConfigError, PlausibilityGate,
};
use tandem_core::mighty::{Calibration, Pressures, WrenchMap, parse_line};
use thiserror::Error;

use super::latest_sample::{SamplePublisher, SampleReader, SensorSample, latest_sample};
use super::line_framer::{FrameEvent, LineFramer};
use super::pressure_recorder::PressureRecorder;
use super::sensor_gate::GateBoard;
use super::serial_health::{Counters, SerialHealth, SerialHealthReader};

/// The Teensy's baud rate (DESIGN §4).
pub const MIGHTY_BAUD: u32 = 115_200;
/// Longest line accepted: five numbers and commas fit in well under this.
pub const MAX_LINE_BYTES: usize = 128;
/// Where auto-detection looks.
pub const DETECT_DIR: &str = "/dev";
/// Prefix of the device names auto-detection accepts.
pub const DETECT_PREFIX: &str = "ttyACM";

/// How to open and read the cup.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialConfig {
    /// `--sensor PATH`; `None` picks the first `/dev/ttyACM*`.
    pub port: Option<PathBuf>,
    /// Baud rate (ignored by a pty).
    pub baud: u32,
    /// The pressure-to-force map.
    pub calibration: Calibration,
    /// The plausibility gate's limits (DESIGN §8).
    pub plausibility: PlausibilityConfig,
    /// Longest line accepted, bytes.
    pub max_line_bytes: usize,
    /// How long a read waits before checking for shutdown.
    pub read_timeout: Duration,
    /// Pause between reopen attempts after the port failed.
    pub reopen_interval: Duration,
}

impl Default for SerialConfig {
    fn default() -> Self {
        Self {
            port: None,
            baud: MIGHTY_BAUD,
            calibration: Calibration::default(),
            plausibility: PlausibilityConfig::default(),
            max_line_bytes: MAX_LINE_BYTES,
            read_timeout: Duration::from_millis(50),
            reopen_interval: Duration::from_millis(250),
        }
    }
}

/// Why the link could not start.
#[derive(Debug, Error)]
pub enum SerialError {
    /// `--sensor` was not given and no `/dev/ttyACM*` exists.
    #[error(
        "no MIGHTY serial port found: no {DETECT_DIR}/{DETECT_PREFIX}* device (give --sensor PATH)"
    )]
    NoPortFound,
    /// The port exists but could not be opened or configured.
    #[error("opening MIGHTY serial port {path}: {source}")]
    Open {
        /// The port.
        path: PathBuf,
        /// The serial library's error.
        source: serialport::Error,
    },
    /// The reader thread could not be started.
    #[error("starting the MIGHTY reader thread: {0}")]
    Thread(std::io::Error),
    /// A plausibility limit breaks its rule.
    #[error("MIGHTY plausibility limits: {0}")]
    Plausibility(#[from] PlausibilityConfigError),
}

/// The first `/dev/ttyACM*` in name order.
///
/// # Errors
/// [`SerialError::NoPortFound`] when there is none.
pub fn detect_port() -> Result<PathBuf, SerialError> {
    detect_port_in(Path::new(DETECT_DIR))
}

fn detect_port_in(dir: &Path) -> Result<PathBuf, SerialError> {
    let entries = std::fs::read_dir(dir).map_err(|_| SerialError::NoPortFound)?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(DETECT_PREFIX))
        .map(|e| e.path())
        .collect();
    found.sort();
    found.into_iter().next().ok_or(SerialError::NoPortFound)
}

/// Opens `path` as 8N1 at `baud`, raw, with `timeout` on reads, and
/// discards what the driver buffered before: lines that waited there are
/// old, and would otherwise arrive looking fresh.
///
/// # Errors
/// [`SerialError::Open`].
pub fn open_port(path: &Path, baud: u32, timeout: Duration) -> Result<TTYPort, SerialError> {
    let port = serialport::new(path.to_string_lossy(), baud)
        .data_bits(DataBits::Eight)
        .parity(Parity::None)
        .stop_bits(StopBits::One)
        .flow_control(FlowControl::None)
        .timeout(timeout)
        .open_native()
        .map_err(|source| SerialError::Open {
            path: path.to_owned(),
            source,
        })?;
    // A device that cannot flush still works; its first lines are just old.
    let _ = port.clear(ClearBuffer::Input);
    Ok(port)
}

/// Pressures → forces → wrench, precomputed once (DESIGN §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleConverter {
    /// The pressure-to-force map.
    pub calibration: Calibration,
    /// The force-to-wrench map.
    pub wrench: WrenchMap,
}

impl SampleConverter {
    /// A converter with the default cup geometry.
    #[must_use]
    pub fn new(calibration: Calibration) -> Self {
        Self {
            calibration,
            wrench: WrenchMap::default(),
        }
    }

    /// The calibrated sample of `pressures`, read at `received_at`, with
    /// the verdict of `gate` on it: no sample leaves here unjudged.
    #[must_use]
    pub fn convert(
        &self,
        pressures: Pressures,
        seq: u64,
        received_at: Instant,
        gate: &mut PlausibilityGate,
    ) -> SensorSample {
        let chamber_forces_n = self.calibration.chamber_forces(&pressures);
        let u_h = self.wrench.apply(&chamber_forces_n);
        SensorSample {
            seq,
            received_at,
            pressures,
            chamber_forces_n,
            u_h,
            vacuum_lost: self.calibration.vacuum_lost(&pressures),
            verdict: gate.check(&pressures, &chamber_forces_n, &u_h),
        }
    }
}

/// The running link: the reader thread and the handles to its output.
/// Dropping it stops and joins the thread.
#[derive(Debug)]
pub struct MightyLink {
    path: PathBuf,
    samples: SampleReader,
    health: SerialHealthReader,
    recorder: Arc<PressureRecorder>,
    gate_board: Arc<GateBoard>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl MightyLink {
    /// Opens the port (or the first `/dev/ttyACM*`) and starts the reader
    /// thread `mighty-reader`.
    ///
    /// # Errors
    /// Invalid plausibility limits, no port found, the port cannot be
    /// opened, or no thread.
    pub fn open(config: &SerialConfig) -> Result<Self, SerialError> {
        let gate = PlausibilityGate::new(config.plausibility)?;
        let path = match &config.port {
            Some(p) => p.clone(),
            None => detect_port()?,
        };
        let port = open_port(&path, config.baud, config.read_timeout)?;
        let (publisher, samples) = latest_sample();
        let counters = Arc::new(Counters::default());
        counters.connected.store(true, Ordering::Relaxed);
        let stop = Arc::new(AtomicBool::new(false));
        let recorder = Arc::new(PressureRecorder::default());
        let gate_board = GateBoard::new(config.plausibility);
        let reader = Reader {
            gate,
            gate_board: Arc::clone(&gate_board),
            recorder: Arc::clone(&recorder),
            path: path.clone(),
            config: config.clone(),
            converter: SampleConverter::new(config.calibration),
            publisher,
            counters: Arc::clone(&counters),
            stop: Arc::clone(&stop),
        };
        let thread = std::thread::Builder::new()
            .name("mighty-reader".into())
            .spawn(move || reader.run(port))
            .map_err(SerialError::Thread)?;
        Ok(Self {
            path,
            samples,
            health: SerialHealthReader::new(counters),
            recorder,
            gate_board,
            stop,
            thread: Some(thread),
        })
    }

    /// The port in use.
    #[must_use]
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A reader of the latest sample (clone it into the control thread).
    #[must_use]
    pub fn samples(&self) -> SampleReader {
        self.samples.clone()
    }

    /// A reader of the link's counters.
    #[must_use]
    pub fn health_reader(&self) -> SerialHealthReader {
        self.health.clone()
    }

    /// The counters now.
    #[must_use]
    pub fn health(&self) -> SerialHealth {
        self.health.health()
    }

    /// The plausibility gate's counters (for `GET /api/state`).
    #[must_use]
    pub fn gate_board(&self) -> Arc<GateBoard> {
        Arc::clone(&self.gate_board)
    }

    /// The raw-pressure recorder fed by the reader thread (calibration).
    #[must_use]
    pub fn recorder(&self) -> Arc<PressureRecorder> {
        Arc::clone(&self.recorder)
    }
}

impl Drop for MightyLink {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            // A panicked reader has nothing left to clean up.
            let _ = thread.join();
        }
    }
}

/// The reader thread's state.
struct Reader {
    path: PathBuf,
    config: SerialConfig,
    converter: SampleConverter,
    gate: PlausibilityGate,
    gate_board: Arc<GateBoard>,
    publisher: SamplePublisher,
    recorder: Arc<PressureRecorder>,
    counters: Arc<Counters>,
    stop: Arc<AtomicBool>,
}

impl Reader {
    fn run(mut self, first: TTYPort) {
        let mut framer = LineFramer::new(self.config.max_line_bytes);
        let mut port = Some(first);
        let mut buf = [0u8; 256];
        while !self.stop.load(Ordering::Relaxed) {
            let Some(open) = port.as_mut() else {
                std::thread::sleep(self.config.reopen_interval);
                port = self.reopen();
                framer.resync();
                // Samples before the gap are no reference for those after.
                self.gate.forget();
                continue;
            };
            match std::io::Read::read(open, &mut buf) {
                Ok(0) => self.lost(&mut port),
                Ok(n) => framer.push(&buf[..n], |event| self.on_event(event)),
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(_) => self.lost(&mut port),
            }
        }
        self.counters.connected.store(false, Ordering::Relaxed);
    }

    fn lost(&self, port: &mut Option<TTYPort>) {
        self.counters.read_errors.fetch_add(1, Ordering::Relaxed);
        self.counters.connected.store(false, Ordering::Relaxed);
        *port = None;
    }

    fn reopen(&self) -> Option<TTYPort> {
        let port = open_port(&self.path, self.config.baud, self.config.read_timeout).ok()?;
        self.counters.reopens.fetch_add(1, Ordering::Relaxed);
        self.counters.connected.store(true, Ordering::Relaxed);
        Some(port)
    }

    fn on_event(&mut self, event: FrameEvent<'_>) {
        let c = &*self.counters;
        match event {
            FrameEvent::Line(bytes) => {
                let parsed = std::str::from_utf8(bytes).ok().map(parse_line);
                if let Some(Ok(pressures)) = parsed {
                    let seq = c.lines_ok.fetch_add(1, Ordering::Relaxed) + 1;
                    let now = Instant::now();
                    let sample = self.converter.convert(pressures, seq, now, &mut self.gate);
                    self.publisher.publish(&sample);
                    self.gate_board.store(self.gate.counts());
                    self.recorder.push(now, &pressures);
                } else {
                    c.malformed.fetch_add(1, Ordering::Relaxed);
                }
            }
            FrameEvent::Overlong => {
                c.overlong.fetch_add(1, Ordering::Relaxed);
            }
            FrameEvent::PartialDropped => {
                c.partial_dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detection_takes_the_first_tty_acm_in_name_order() {
        let dir = std::env::temp_dir().join(format!("tandem-detect-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        assert!(matches!(
            detect_port_in(&dir),
            Err(SerialError::NoPortFound)
        ));
        for name in ["ttyUSB0", "ttyACM1", "ttyACM0"] {
            std::fs::write(dir.join(name), b"").expect("file");
        }
        assert_eq!(detect_port_in(&dir).expect("found"), dir.join("ttyACM0"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn conversion_applies_calibration_and_wrench_map_and_judges() {
        let cal = Calibration::default();
        let converter = SampleConverter::new(cal);
        let mut gate = PlausibilityGate::new(PlausibilityConfig::default()).expect("valid");
        // 10 N of pull shared by the four chambers: r_i = −2.5 / c each.
        let pv = 300.0;
        let chambers = std::array::from_fn(|i| cal.a[i] * pv + cal.b[i] - 2.5 / cal.c);
        let pulled = Pressures {
            chambers,
            vacuum: pv,
        };
        let s = converter.convert(pulled, 1, Instant::now(), &mut gate);
        for f in s.chamber_forces_n {
            assert!((f + 2.5).abs() < 1e-9, "{f}");
        }
        assert!((s.u_h[0] - 10.0).abs() < 1e-9, "{:?}", s.u_h);
        assert!(s.u_h[1].abs() < 1e-9 && s.u_h[2].abs() < 1e-9);
        assert!(!s.vacuum_lost);
        assert!(s.verdict.is_accepted());
        // The vacuum goes: p_v jumps by 300, rejected once, then confirmed.
        let gone = Pressures {
            chambers,
            vacuum: 600.0,
        };
        let lost = converter.convert(gone, 2, Instant::now(), &mut gate);
        assert!(lost.vacuum_lost);
        assert!(!lost.verdict.is_accepted(), "{:?}", lost.verdict);
        let again = converter.convert(gone, 3, Instant::now(), &mut gate);
        assert!(again.vacuum_lost && again.verdict.is_accepted());
    }
}
