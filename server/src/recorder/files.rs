//! The recordings directory: names, the listing, and which file names may
//! be downloaded (no path ever leaves the directory).

use std::path::Path;

use serde::Serialize;

/// One trial in the listing.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RecordingInfo {
    /// File stem (`trial-YYYYMMDD-HHMMSS-NNN`).
    pub name: String,
    /// Size (bytes) of the log CSV.
    pub csv_bytes: u64,
    /// Size (bytes) of the MCAP file.
    pub mcap_bytes: u64,
    /// Download paths under `/api/recordings/`.
    pub files: Vec<String>,
}

const EXTENSIONS: [&str; 3] = ["csv", "mcap", "events.jsonl"];

/// True for `<stem>.csv|.mcap|.events.jsonl` with a stem of letters,
/// digits, `-` and `_` only.
#[must_use]
pub fn is_recording_file(file: &str) -> bool {
    EXTENSIONS.iter().any(|ext| {
        file.strip_suffix(ext)
            .and_then(|s| s.strip_suffix('.'))
            .is_some_and(|stem| {
                !stem.is_empty()
                    && stem
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
            })
    })
}

/// The trials in `dir`, newest name last.
///
/// # Errors
/// The directory could not be read.
pub fn list_recordings(dir: &Path) -> std::io::Result<Vec<RecordingInfo>> {
    let mut out: Vec<RecordingInfo> = Vec::new();
    if !dir.exists() {
        return Ok(out);
    }
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(stem) = file.strip_suffix(".csv") else {
            continue;
        };
        if !is_recording_file(&file) {
            continue;
        }
        let size = |ext: &str| {
            std::fs::metadata(dir.join(format!("{stem}.{ext}")))
                .map(|m| m.len())
                .ok()
        };
        let files = EXTENSIONS
            .iter()
            .filter(|ext| size(ext).is_some())
            .map(|ext| format!("{stem}.{ext}"))
            .collect();
        out.push(RecordingInfo {
            name: stem.to_owned(),
            csv_bytes: size("csv").unwrap_or(0),
            mcap_bytes: size("mcap").unwrap_or(0),
            files,
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// `YYYYMMDD-HHMMSS` (UTC) of a Unix time in seconds (civil-from-days).
#[must_use]
pub fn utc_stamp(unix_s: u64) -> String {
    let days = i64::try_from(unix_s / 86_400).unwrap_or(0);
    let secs = unix_s % 86_400;
    // Howard Hinnant's days-to-civil, for the proleptic Gregorian calendar.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        secs / 3600,
        secs % 3600 / 60,
        secs % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stamps_by_hand() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-13 15:30:45 UTC.
        assert_eq!(utc_stamp(1_797_175_845), "20261213-153045");
        // A leap day.
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }

    #[test]
    fn only_plain_names_are_downloadable() {
        assert!(is_recording_file("trial-20261213-153045-001.csv"));
        assert!(is_recording_file("trial_1.mcap"));
        assert!(is_recording_file("t.events.jsonl"));
        for bad in [
            "../x.csv",
            "a/b.csv",
            ".csv",
            "x.txt",
            "x.csv.bak",
            "x y.csv",
            "%2e%2e.csv",
        ] {
            assert!(!is_recording_file(bad), "{bad}");
        }
    }
}
