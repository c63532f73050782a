//! A recorded trial read back as the lag fit's ticks
//! ([`tandem_core::barrier::lag_fit`]): the MCAP's `/control/command`
//! (the yaw rate commanded, the tick's grid index and dt) paired with
//! `/pose` (the heading the robot reported) of the same record. The log
//! CSV holds the controller's pose only; the robot's is in the MCAP, which
//! the recorder writes from every record. Used by `POST
//! /api/calibration/lag` and `tandem calibrate lag` alike.

use std::io::Read;
use std::path::Path;

use tandem_core::barrier::lag_fit::LagTick;
use tandem_core::foxglove::channels::signals::{Command, Pose};
use thiserror::Error;

/// The largest MCAP read whole (bytes): a lag drive is tens of seconds
/// (about 1 MB a second); an hour's trial is no lag drive and would hold
/// gigabytes in memory.
pub const MAX_DRIVE_MCAP_BYTES: u64 = 256 << 20;

/// Why a trial gave no drive.
#[derive(Debug, Error)]
pub enum DriveLogError {
    /// The file could not be opened or read.
    #[error("its MCAP could not be read: {0}")]
    Io(#[from] std::io::Error),
    /// Larger than [`MAX_DRIVE_MCAP_BYTES`].
    #[error("its MCAP is {bytes} bytes: a lag drive is under a few minutes (at most 256 MiB read)")]
    TooLarge {
        /// Its size.
        bytes: u64,
    },
    /// Not an MCAP file.
    #[error("it is not an MCAP file: {0}")]
    NotMcap(String),
    /// No record with both a command and a pose.
    #[error("its MCAP holds no record with both /control/command and /pose")]
    Empty,
}

/// Reads `path` (a trial's `NAME.mcap`; not followed if a symlink) into
/// ticks.
///
/// # Errors
/// The file is missing, too large, not MCAP, or holds no record.
pub fn read_lag_ticks(path: &Path) -> Result<Vec<LagTick>, DriveLogError> {
    let file = super::open_regular(path)?;
    let bytes = file.metadata()?.len();
    if bytes > MAX_DRIVE_MCAP_BYTES {
        return Err(DriveLogError::TooLarge { bytes });
    }
    let mut data = Vec::new();
    file.take(MAX_DRIVE_MCAP_BYTES + 1).read_to_end(&mut data)?;
    lag_ticks(&data)
}

/// The ticks of an MCAP's bytes. A trial still being written (or cut off)
/// is read up to its last whole chunk.
///
/// # Errors
/// Not MCAP, or no record.
pub fn lag_ticks(data: &[u8]) -> Result<Vec<LagTick>, DriveLogError> {
    let stream =
        mcap::MessageStream::new(data).map_err(|e| DriveLogError::NotMcap(e.to_string()))?;
    let mut ticks = Vec::new();
    let mut command: Option<Command> = None;
    // The last record kept: its grid index and time.
    let mut last: Option<(u64, f64)> = None;
    for message in stream {
        let Ok(message) = message else { break };
        match message.channel.topic.as_str() {
            "/control/command" => command = serde_json::from_slice(&message.data).ok(),
            "/pose" => {
                let Ok(pose) = serde_json::from_slice::<Pose>(&message.data) else {
                    continue;
                };
                let Some(cmd) = command.take().filter(|c| c.t.to_bits() == pose.t.to_bits()) else {
                    continue;
                };
                // Records missing: the grid index moved on by more than
                // the periods this tick skipped.
                let gap = last.is_some_and(|(seq, _)| cmd.seq > seq + cmd.skipped + 1);
                let dt_s = match last {
                    Some((_, t)) if gap => cmd.t - t,
                    _ => cmd.dt,
                };
                last = Some((cmd.seq, cmd.t));
                ticks.push(LagTick {
                    dt_s,
                    gap,
                    omega_cmd: cmd.v[2],
                    heading_rad: pose.robot_pose[2],
                });
            }
            _ => {}
        }
    }
    if ticks.is_empty() {
        Err(DriveLogError::Empty)
    } else {
        Ok(ticks)
    }
}
