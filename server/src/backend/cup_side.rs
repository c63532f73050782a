//! The MIGHTY cup's half of every robot backend (Go1, Go2, ROS 2 base):
//! the serial link opened with its calibration and gate, and, per tick on
//! the control thread, the held sample (sample-and-hold: `fresh` when a
//! new one came), its age and the sensor link's health against its
//! timeout. No allocation: a seqlock read and a few atomics.

use std::path::Path;
use std::time::{Duration, Instant};

use tandem_core::control::LinkStatus;
use tandem_core::mighty::plausibility::{PlausibilityConfig, Verdict};

use crate::links::calibration_file::{self, CalibrationFileError};
use crate::links::latest_sample::{SampleReader, SensorSample};
use crate::links::mighty_serial::{MightyLink, SerialConfig, SerialError};
use crate::links::serial_health::SerialHealthReader;

/// Why the cup's link could not open.
#[derive(Debug, thiserror::Error)]
pub enum CupError {
    /// The calibration file.
    #[error(transparent)]
    Calibration(#[from] CalibrationFileError),
    /// The serial port.
    #[error(transparent)]
    Serial(#[from] SerialError),
}

/// The cup's link and what the loop holds of it.
#[derive(Debug)]
pub struct CupSide {
    link: MightyLink,
    samples: SampleReader,
    serial: SerialHealthReader,
    held: Option<SensorSample>,
    timeout: Duration,
}

/// One tick's view of the cup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CupTick {
    /// The held sample (zeros, accepted, before the first).
    pub held: SensorSample,
    /// A new sample came since the last tick.
    pub fresh: bool,
    /// The held sample's age; `None` before the first.
    pub age: Option<Duration>,
    /// The sensor link's health.
    pub link: LinkStatus,
}

impl CupTick {
    /// A lost vacuum counts only once the gate accepted the sample that
    /// says so (one corrupted p_v must not latch `detached`).
    #[must_use]
    pub fn detached(&self) -> bool {
        self.held.vacuum_lost && self.held.verdict.is_accepted()
    }
}

impl CupSide {
    /// Loads the calibration (`None`: the authors' constants) and opens
    /// the port (`None`: the first /dev/ttyACM*) with its reader thread.
    ///
    /// # Errors
    /// [`CupError`] naming the file or the port.
    pub fn open(
        port: Option<&Path>,
        calibration: Option<&Path>,
        plausibility: PlausibilityConfig,
        timeout_s: f64,
    ) -> Result<Self, CupError> {
        let calibration = calibration_file::load(calibration)?;
        let link = MightyLink::open(&SerialConfig {
            port: port.map(Path::to_path_buf),
            calibration,
            plausibility,
            ..SerialConfig::default()
        })?;
        Ok(Self {
            samples: link.samples(),
            serial: link.health_reader(),
            link,
            held: None,
            timeout: Duration::from_secs_f64(timeout_s),
        })
    }

    /// The link (for its path, health, gate and recorder).
    #[must_use]
    pub fn link(&self) -> &MightyLink {
        &self.link
    }

    /// This tick's view (control thread).
    pub fn tick(&mut self, now: Instant) -> CupTick {
        let fresh = match self.samples.latest() {
            Some(s) if self.held.is_none_or(|h| h.seq != s.seq) => {
                self.held = Some(s);
                true
            }
            _ => false,
        };
        let age = self.held.map(|s| s.age(now));
        let link = LinkStatus::classify(
            self.serial.connected(),
            age.map_or(f64::INFINITY, |d| d.as_secs_f64()),
            self.timeout.as_secs_f64(),
        );
        let held = self.held.unwrap_or(SensorSample {
            seq: 0,
            received_at: now,
            pressures: tandem_core::mighty::Pressures::default(),
            chamber_forces_n: [0.0; 4],
            u_h: [0.0; 3],
            vacuum_lost: false,
            verdict: Verdict::Accepted,
        });
        CupTick {
            held,
            fresh,
            age,
            link,
        }
    }

    /// Forgets the held sample: the next tick judges the link anew, and a
    /// sample still saying "vacuum lost" latches again.
    pub fn reset(&mut self) {
        self.held = None;
    }
}
