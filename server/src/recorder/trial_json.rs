//! `NAME.trial.json`, written whole: a temporary file beside it, synced,
//! then renamed over it, so a reader (or a crash) only ever finds the
//! previous version or the new one, never half of one. Rewritten every
//! [`JSON_EVERY`] while the trial runs and once more, `complete`, at its
//! end.

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use tandem_core::trial::record::{Software, TrialRecord};

/// How often the file is rewritten while the trial runs.
pub const JSON_EVERY: Duration = Duration::from_secs(2);

/// What wrote the trial: the package version and, when built from a git
/// checkout, its commit (server/build.rs).
#[must_use]
pub fn software() -> Software {
    Software {
        version: env!("CARGO_PKG_VERSION").to_owned(),
        commit: option_env!("TANDEM_GIT_COMMIT").map(str::to_owned),
    }
}

/// Writes `record` to `path` atomically.
///
/// # Errors
/// Any I/O error; the previous version is then left as it was.
pub fn write_atomically(path: &Path, record: &TrialRecord) -> std::io::Result<()> {
    let bytes = serde_json::to_vec_pretty(record).map_err(std::io::Error::other)?;
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{file_name}.tmp"));
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(&bytes)?;
        f.write_all(b"\n")?;
        f.sync_data()?;
    }
    std::fs::rename(&tmp, path)
}

/// Reads a trial file.
///
/// # Errors
/// I/O, or JSON that is not a [`TrialRecord`] (the error names where).
pub fn read(path: &Path) -> Result<TrialRecord, String> {
    // A file of the recordings directory: a regular one, not followed
    // through a link, never a FIFO's wait.
    let mut text = String::new();
    super::open_regular(path)
        .and_then(|mut f| std::io::Read::read_to_string(&mut f, &mut text))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}
