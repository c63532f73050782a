//! A raw pseudo-terminal pair for the stand-in cup: the fake writes lines to
//! the master, and the serial reader opens the slave's path like any
//! `/dev/ttyACM*`.

use std::fs::File;
use std::io::Write;
use std::os::fd::OwnedFd;
use std::path::{Path, PathBuf};

use nix::fcntl::{FcntlArg, OFlag, fcntl};
use nix::pty::openpty;
use nix::sys::termios::{SetArg, cfmakeraw, tcgetattr, tcsetattr};
use nix::unistd::ttyname;
use thiserror::Error;

/// Why a pty could not be made.
#[derive(Debug, Error)]
pub enum PtyError {
    /// A system call failed.
    #[error("{call} on the pseudo-terminal failed: {source}")]
    Sys {
        /// The call.
        call: &'static str,
        /// The errno.
        source: nix::Error,
    },
}

fn sys(call: &'static str) -> impl FnOnce(nix::Error) -> PtyError {
    move |source| PtyError::Sys { call, source }
}

/// A pty pair in raw mode (no echo, no line editing, no CR/LF mapping).
///
/// The slave stays open here for the pair's lifetime, so a reader that
/// closes and reopens it never makes the master see a hang-up; the master is
/// non-blocking, so a reader that stops reading makes writes fail with
/// `WouldBlock` rather than stall the writer.
#[derive(Debug)]
pub struct Pty {
    master: File,
    // Held open, never read: see the type's docs.
    _slave: OwnedFd,
    slave_path: PathBuf,
}

impl Pty {
    /// Opens a raw pty pair.
    ///
    /// # Errors
    /// [`PtyError`] naming the call that failed.
    pub fn open_raw() -> Result<Self, PtyError> {
        let pair = openpty(None, None).map_err(sys("openpty"))?;
        let mut termios = tcgetattr(&pair.slave).map_err(sys("tcgetattr"))?;
        cfmakeraw(&mut termios);
        tcsetattr(&pair.slave, SetArg::TCSANOW, &termios).map_err(sys("tcsetattr"))?;
        let slave_path = ttyname(&pair.slave).map_err(sys("ttyname"))?;
        let flags = fcntl(&pair.master, FcntlArg::F_GETFL).map_err(sys("fcntl(F_GETFL)"))?;
        let flags = OFlag::from_bits_retain(flags) | OFlag::O_NONBLOCK;
        fcntl(&pair.master, FcntlArg::F_SETFL(flags)).map_err(sys("fcntl(F_SETFL)"))?;
        Ok(Self {
            master: File::from(pair.master),
            _slave: pair.slave,
            slave_path,
        })
    }

    /// The slave's path (e.g. `/dev/pts/3`): what `--sensor` takes.
    #[must_use]
    pub fn slave_path(&self) -> &Path {
        &self.slave_path
    }

    /// Writes all of `bytes` to the master, or none if the pty's buffer is
    /// full (nobody reading): returns whether it was written.
    ///
    /// # Errors
    /// Any error other than a full buffer.
    pub fn write_all_or_drop(&mut self, bytes: &[u8]) -> std::io::Result<bool> {
        match self.master.write(bytes) {
            Ok(n) if n == bytes.len() => Ok(true),
            // A short write: finish it, waiting briefly, so no line is cut.
            Ok(n) => self.finish(&bytes[n..]).map(|()| true),
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => Ok(false),
            Err(e) => Err(e),
        }
    }

    fn finish(&mut self, mut rest: &[u8]) -> std::io::Result<()> {
        for _ in 0..100 {
            match self.master.write(rest) {
                Ok(n) if n == rest.len() => return Ok(()),
                Ok(n) => rest = &rest[n..],
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
                Err(e) => return Err(e),
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        Err(std::io::Error::new(
            std::io::ErrorKind::TimedOut,
            "pty reader stopped mid-line",
        ))
    }
}
