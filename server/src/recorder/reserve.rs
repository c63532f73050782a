//! A little disk space held back for the one write that must succeed on a
//! full disk: the trial file that says the recording failed, why, and up
//! to when its files hold. The recorder keeps a hidden file of
//! [`RESERVE_BYTES`] in the recordings folder (not a recording: the
//! listing ignores it); when a write fails it removes the file, and the
//! space it frees takes the note. It is made again at the next trial's
//! start, once there is room.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Space held back: a trial file of a few minutes' commands fits.
pub const RESERVE_BYTES: usize = 64 * 1024;

/// The reserve file of one recordings folder.
#[derive(Debug)]
pub struct SpaceReserve {
    path: PathBuf,
}

impl SpaceReserve {
    /// The reserve of `dir` (nothing is written yet).
    #[must_use]
    pub fn of(dir: &Path) -> Self {
        Self {
            path: dir.join(".tandem-space-reserve"),
        }
    }

    /// Makes sure the space is held: written in full, synced. A disk too
    /// full for it leaves none (and says so once in the log).
    pub fn hold(&self) {
        if std::fs::metadata(&self.path).is_ok_and(|m| m.len() >= RESERVE_BYTES as u64) {
            return;
        }
        let written = std::fs::File::create(&self.path).and_then(|mut f| {
            f.write_all(&[0u8; RESERVE_BYTES])?;
            f.sync_all()
        });
        if let Err(e) = written {
            let _ = std::fs::remove_file(&self.path);
            tracing::warn!(
                "{}: no space held back for a failure note: {e}",
                self.path.display()
            );
        }
    }

    /// Frees the space (before the failure note is written).
    pub fn release(&self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reserve_is_held_and_released() {
        let dir = std::env::temp_dir().join(format!("tandem-reserve-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let r = SpaceReserve::of(&dir);
        r.hold();
        let len = std::fs::metadata(dir.join(".tandem-space-reserve"))
            .expect("held")
            .len();
        assert_eq!(len, RESERVE_BYTES as u64);
        assert!(!crate::recorder::is_recording_file(".tandem-space-reserve"));
        r.release();
        assert!(!dir.join(".tandem-space-reserve").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
