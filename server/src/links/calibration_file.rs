//! The calibration JSON file (DESIGN §4): a [`Calibration`] with any subset
//! of its fields (the rest are the authors' constants), validated on load.
//!
//! ```json
//! { "c": 0.4172, "a": [-0.1413, -0.1516, -0.1508, -0.1581],
//!   "b": [1154.1961, 1160.9208, 1161.5481, 1167.7184],
//!   "dead_zone": 5.0, "vacuum_lost_threshold": 500.0 }
//! ```

use std::path::{Path, PathBuf};

use tandem_core::mighty::Calibration;
use thiserror::Error;

/// Why a calibration could not be used.
#[derive(Debug, Error)]
pub enum CalibrationFileError {
    /// The file could not be read.
    #[error("reading calibration file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not JSON, or an unknown field.
    #[error("calibration file {path}: {source}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message (names the field and position).
        source: serde_json::Error,
    },
    /// A field breaks its rule.
    #[error("calibration field `{field}` {rule}")]
    Invalid {
        /// The field's JSON name.
        field: &'static str,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The file could not be written.
    #[error("writing calibration file {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// Checks the rules a usable calibration keeps.
///
/// # Errors
/// [`CalibrationFileError::Invalid`] naming the first field that breaks one.
pub fn validate(cal: &Calibration) -> Result<(), CalibrationFileError> {
    let invalid = |field, rule| Err(CalibrationFileError::Invalid { field, rule });
    if !(cal.c.is_finite() && cal.c > 0.0) {
        return invalid("c", "must be finite and > 0 (N per pressure unit)");
    }
    if !cal.a.iter().all(|x| x.is_finite()) {
        return invalid("a", "must be four finite numbers");
    }
    if !cal.b.iter().all(|x| x.is_finite()) {
        return invalid("b", "must be four finite numbers");
    }
    if !(cal.dead_zone.is_finite() && cal.dead_zone >= 0.0) {
        return invalid("dead_zone", "must be finite and >= 0");
    }
    if !cal.vacuum_lost_threshold.is_finite() {
        return invalid("vacuum_lost_threshold", "must be finite");
    }
    Ok(())
}

/// Parses and validates calibration JSON text (`path` only names it in errors).
///
/// # Errors
/// A parse error or a broken rule.
pub fn parse(text: &str, path: &Path) -> Result<Calibration, CalibrationFileError> {
    let cal: Calibration =
        serde_json::from_str(text).map_err(|source| CalibrationFileError::Parse {
            path: path.to_owned(),
            source,
        })?;
    validate(&cal)?;
    Ok(cal)
}

/// Loads a calibration file, or the authors' constants when `path` is `None`.
///
/// # Errors
/// An unreadable file, a parse error or a broken rule.
pub fn load(path: Option<&Path>) -> Result<Calibration, CalibrationFileError> {
    let Some(path) = path else {
        return Ok(Calibration::default());
    };
    let text = std::fs::read_to_string(path).map_err(|source| CalibrationFileError::Read {
        path: path.to_owned(),
        source,
    })?;
    parse(&text, path)
}

/// Writes `cal` as pretty JSON (after validating it).
///
/// # Errors
/// A broken rule or an unwritable file.
pub fn save(path: &Path, cal: &Calibration) -> Result<(), CalibrationFileError> {
    validate(cal)?;
    let mut text =
        serde_json::to_string_pretty(cal).map_err(|source| CalibrationFileError::Parse {
            path: path.to_owned(),
            source,
        })?;
    text.push('\n');
    std::fs::write(path, text).map_err(|source| CalibrationFileError::Write {
        path: path.to_owned(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_files_fill_in_the_authors_constants() {
        let cal = parse(r#"{"c": 0.5}"#, Path::new("x.json")).expect("valid");
        assert!((cal.c - 0.5).abs() < 1e-12);
        assert_eq!(cal.b, Calibration::default().b);
    }

    #[test]
    fn bad_files_name_the_field() {
        let err = parse(r#"{"c": -1}"#, Path::new("x.json")).expect_err("negative c");
        assert!(err.to_string().contains("`c`"), "{err}");
        let err = parse(r#"{"dead_zone": -1}"#, Path::new("x.json")).expect_err("dz");
        assert!(err.to_string().contains("dead_zone"), "{err}");
        let err = parse(r#"{"scale": 1}"#, Path::new("x.json")).expect_err("unknown");
        assert!(err.to_string().contains("scale"), "{err}");
    }

    #[test]
    fn save_then_load_round_trips() {
        let dir = std::env::temp_dir().join(format!("tandem-cal-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("cal.json");
        let cal = Calibration {
            c: 0.3,
            ..Calibration::default()
        };
        save(&path, &cal).expect("save");
        assert_eq!(load(Some(&path)).expect("load"), cal);
        assert_eq!(load(None).expect("default"), Calibration::default());
        std::fs::remove_dir_all(&dir).ok();
    }
}
