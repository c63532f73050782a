//! Opening a file of the recordings directory for reading: only a regular
//! file, never through a symlink, and never a wait. A FIFO named like a
//! trial would block `open(2)` (a fit request hung on one), and a symlink
//! out of the directory would make the API an oracle for any file the
//! server may read; the name rules (`is_recording_file`) already keep a
//! request inside the directory, so refusing a link in the last component
//! and anything but a regular file is what is left.

use std::fs::{File, OpenOptions};
use std::io;
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;

/// The error for a name that is in the directory but not a regular file.
fn not_regular(path: &Path) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{} is not a regular file", path.display()),
    )
}

/// Opens `path` read-only if it is a regular file: `O_NOFOLLOW` refuses a
/// symlink (ELOOP), `O_NONBLOCK` makes a FIFO's open return at once, and
/// the open file's own type is checked (no race with a rename between a
/// check and the open). `O_NONBLOCK` changes nothing for a regular file.
///
/// # Errors
/// The open's error, or `InvalidInput` for a symlink, FIFO, device or
/// directory.
pub fn open_regular(path: &Path) -> io::Result<File> {
    let file = OpenOptions::new()
        .read(true)
        .custom_flags(nix::libc::O_NOFOLLOW | nix::libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| {
            if e.raw_os_error() == Some(nix::libc::ELOOP) {
                not_regular(path)
            } else {
                e
            }
        })?;
    if file.metadata()?.file_type().is_file() {
        Ok(file)
    } else {
        Err(not_regular(path))
    }
}

/// The length of `path` if it is a regular file (a symlink is not
/// followed), for the listing.
#[must_use]
pub fn regular_len(path: &Path) -> Option<u64> {
    std::fs::symlink_metadata(path)
        .ok()
        .filter(std::fs::Metadata::is_file)
        .map(|m| m.len())
}

#[cfg(test)]
mod tests {
    use std::io::Read;
    use std::time::{Duration, Instant};

    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("tandem-open-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch");
        dir
    }

    #[test]
    fn only_a_regular_file_opens_and_nothing_waits() {
        let dir = scratch("kinds");
        let file = dir.join("t.csv");
        std::fs::write(&file, b"time(sec)\n0\n").expect("write");
        let mut text = String::new();
        open_regular(&file)
            .expect("a regular file opens")
            .read_to_string(&mut text)
            .expect("read");
        assert_eq!(text, "time(sec)\n0\n");
        assert_eq!(regular_len(&file), Some(12));

        let secret = scratch("outside").join("secret");
        std::fs::write(&secret, b"not a trial").expect("secret");
        let link = dir.join("link.csv");
        std::os::unix::fs::symlink(&secret, &link).expect("symlink");
        let fifo = dir.join("fifo.csv");
        nix::unistd::mkfifo(&fifo, nix::sys::stat::Mode::S_IRWXU).expect("mkfifo");
        let started = Instant::now();
        for path in [&link, &fifo, &dir] {
            let e = open_regular(path).expect_err("refused");
            assert_eq!(
                e.kind(),
                io::ErrorKind::InvalidInput,
                "{}: {e}",
                path.display()
            );
            assert!(e.to_string().contains("not a regular file"), "{e}");
            assert_eq!(regular_len(path), None, "{}", path.display());
        }
        // A FIFO with no writer would block a plain open forever.
        assert!(started.elapsed() < Duration::from_secs(2));
        assert_eq!(
            open_regular(&dir.join("missing.csv"))
                .expect_err("missing")
                .kind(),
            io::ErrorKind::NotFound
        );
    }
}
