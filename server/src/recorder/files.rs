//! The recordings directory: names, the listing, and which file names may
//! be downloaded (no path ever leaves the directory).
//!
//! A trial's files are claimed, never overwritten: every file is created
//! with `O_CREAT | O_EXCL` ([`create_trial_files`]), so two servers on one
//! directory, or a crash and restart within the same second, cannot
//! truncate each other's trials. The stem is
//! `trial-YYYYMMDD-HHMMSS-NNN` (UTC start second, then the trial's number
//! in this process); a stem already taken by any of the four files moves
//! on to the next free `NNN` for all four together.

use std::fs::{File, OpenOptions};
use std::io::ErrorKind;
use std::path::Path;

/// One trial in the listing: a wire type (`GET /api/recordings`), so it
/// lives in the one contract.
pub use tandem_core::protocol::recordings::RecordingInfo;

/// A trial's files; the CSV first, as [`create_trial_files`] claims a stem
/// by creating its CSV.
const EXTENSIONS: [&str; 4] = ["csv", "mcap", "events.jsonl", "trial.json"];

/// True for `<stem>.csv|.mcap|.events.jsonl|.trial.json` with a stem of letters,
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
        if !is_recording_file(&file) || super::regular_len(&entry.path()).is_none() {
            continue;
        }
        // Regular files only: a link or a FIFO named like a trial's file
        // is not one of its files.
        let size = |ext: &str| super::regular_len(&dir.join(format!("{stem}.{ext}")));
        let files = EXTENSIONS
            .iter()
            .filter(|ext| size(ext).is_some())
            .map(|ext| format!("{stem}.{ext}"))
            .collect();
        // A trial file is small (about 5 kB plus its commands and events).
        let trial = super::trial_json::read(&dir.join(format!("{stem}.trial.json"))).ok();
        out.push(RecordingInfo {
            name: stem.to_owned(),
            csv_bytes: size("csv").unwrap_or(0),
            mcap_bytes: size("mcap").unwrap_or(0),
            files,
            labels: trial.as_ref().map(|t| t.labels.clone()),
            metrics: trial.as_ref().and_then(|t| t.metrics),
            complete: trial.is_some_and(|t| t.complete),
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

/// Most stems [`create_trial_files`] tries before it gives up.
pub const MAX_NAME_TRIES: u32 = 1000;

/// The files of one trial, each created new under one stem.
#[derive(Debug)]
pub struct TrialFiles {
    /// The stem claimed (the one asked for, or a later number).
    pub name: String,
    /// `<name>.csv`.
    pub csv: File,
    /// `<name>.mcap`.
    pub mcap: File,
    /// `<name>.events.jsonl`.
    pub events: File,
    /// `<name>.trial.json`, claimed empty: it is written whole by rename
    /// ([`super::trial_json`]).
    pub trial_json: std::path::PathBuf,
}

/// The next stem after `name`: its trailing number plus one, keeping the
/// width (`…-001` → `…-002`, `…-999` → `…-1000`), or `-2` appended to a
/// stem that ends without one.
#[must_use]
pub fn next_name(name: &str) -> String {
    let digits = name.bytes().rev().take_while(u8::is_ascii_digit).count();
    let (stem, number) = name.split_at(name.len() - digits);
    match number.parse::<u64>() {
        Ok(n) if stem.ends_with('-') => {
            format!("{stem}{:0width$}", n.saturating_add(1), width = digits)
        }
        _ => format!("{name}-2"),
    }
}

fn create_new(path: &Path) -> std::io::Result<File> {
    OpenOptions::new().write(true).create_new(true).open(path)
}

/// Claims `<name>.csv`, `.mcap`, `.events.jsonl` and `.trial.json` in
/// `dir`, each created exclusively (never truncating a file that exists).
/// If any of them
/// exists, the files this call made are removed again and the next stem
/// ([`next_name`]) is tried, so a trial's files always share one stem. The
/// CSV is claimed first: whoever created it owns the stem, which makes the
/// claim safe between processes.
///
/// # Errors
/// An I/O error other than "exists", or [`MAX_NAME_TRIES`] stems taken
/// (`AlreadyExists`).
pub fn create_trial_files(dir: &Path, name: &str) -> std::io::Result<TrialFiles> {
    let mut candidate = name.to_owned();
    'stems: for _ in 0..MAX_NAME_TRIES {
        let path = |ext: &str| dir.join(format!("{candidate}.{ext}"));
        let mut made: Vec<File> = Vec::with_capacity(EXTENSIONS.len());
        for ext in EXTENSIONS {
            match create_new(&path(ext)) {
                Ok(f) => made.push(f),
                Err(e) => {
                    // Give back only what this call made: the file that
                    // exists belongs to someone else.
                    for ext in &EXTENSIONS[..made.len()] {
                        let _ = std::fs::remove_file(path(ext));
                    }
                    if e.kind() != ErrorKind::AlreadyExists {
                        return Err(e);
                    }
                    candidate = next_name(&candidate);
                    continue 'stems;
                }
            }
        }
        let mut made = made.into_iter();
        // Always four here: every extension was created above.
        if let (Some(csv), Some(mcap), Some(events), Some(_json)) =
            (made.next(), made.next(), made.next(), made.next())
        {
            return Ok(TrialFiles {
                trial_json: path("trial.json"),
                name: candidate,
                csv,
                mcap,
                events,
            });
        }
    }
    Err(std::io::Error::new(
        ErrorKind::AlreadyExists,
        format!("{MAX_NAME_TRIES} trial names from {name} on are all taken"),
    ))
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
    fn next_names_count_on_keeping_the_width() {
        assert_eq!(
            next_name("trial-20261213-153045-001"),
            "trial-20261213-153045-002"
        );
        assert_eq!(
            next_name("trial-20261213-153045-009"),
            "trial-20261213-153045-010"
        );
        assert_eq!(
            next_name("trial-20261213-153045-999"),
            "trial-20261213-153045-1000"
        );
        assert_eq!(next_name("t"), "t-2");
        assert_eq!(next_name("t-2"), "t-3");
        assert_eq!(next_name("v2"), "v2-2", "a number only after a dash");
        assert!(is_recording_file(&format!("{}.csv", next_name("t"))));
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("tandem-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        dir
    }

    #[test]
    fn a_taken_name_moves_to_the_next_number_and_never_truncates() {
        use std::io::Write;
        let dir = scratch("taken");
        let name = "trial-20261213-153045-001";
        let mut first = create_trial_files(&dir, name).expect("first");
        assert_eq!(first.name, name);
        first.csv.write_all(b"first trial\n").expect("write");
        // A second writer (another server, or this one after a restart)
        // asks for the same name in the same second.
        let second = create_trial_files(&dir, name).expect("second");
        assert_eq!(second.name, "trial-20261213-153045-002");
        let third = create_trial_files(&dir, name).expect("third");
        assert_eq!(third.name, "trial-20261213-153045-003");
        assert_eq!(
            std::fs::read(dir.join(format!("{name}.csv"))).expect("csv"),
            b"first trial\n",
            "the first trial's file is untouched"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn one_stray_file_of_a_stem_moves_all_three_on() {
        let dir = scratch("stray");
        let name = "trial-20261213-153045-001";
        // Only the MCAP of 001 is left (its CSV was deleted by hand).
        std::fs::write(dir.join(format!("{name}.mcap")), b"old").expect("stray");
        let files = create_trial_files(&dir, name).expect("claim");
        assert_eq!(files.name, "trial-20261213-153045-002");
        assert_eq!(
            std::fs::read(dir.join(format!("{name}.mcap"))).expect("kept"),
            b"old"
        );
        assert!(
            !dir.join(format!("{name}.csv")).exists(),
            "the CSV made for 001 is given back"
        );
        let list = list_recordings(&dir).expect("list");
        let names: Vec<&str> = list.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["trial-20261213-153045-002"]);
        assert_eq!(list[0].files.len(), 4, "all four under one stem");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn concurrent_claims_of_one_name_all_get_their_own() {
        let dir = scratch("race");
        let name = "trial-20261213-153045-001";
        let claimed: Vec<String> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| s.spawn(|| create_trial_files(&dir, name).expect("claim").name))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("join"))
                .collect()
        });
        let mut unique = claimed.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 8, "{claimed:?}");
        assert_eq!(list_recordings(&dir).expect("list").len(), 8);
        let _ = std::fs::remove_dir_all(&dir);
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
