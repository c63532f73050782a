//! The calibration check's input: the file `serve` would load (the flag,
//! else `[go1] calibration`, else the authors' constants), loaded by the
//! same code.

use std::path::Path;

use tandem_core::mighty::Calibration;
use tandem_core::preflight::CalibrationMeasurement;

use crate::links::calibration_file;

/// Loads `path` and says how it went; the sensor is read with the loaded
/// calibration, or with the authors' constants when it did not load (so
/// the sensor's own checks still run, and only `calibration` fails).
#[must_use]
pub fn load(path: Option<&Path>) -> (Calibration, CalibrationMeasurement) {
    let source = path.map_or_else(
        || CalibrationMeasurement::default().source,
        |p| p.display().to_string(),
    );
    match calibration_file::load(path) {
        Ok(cal) => (
            cal,
            CalibrationMeasurement {
                source,
                loaded: Ok(()),
            },
        ),
        Err(e) => (
            Calibration::default(),
            CalibrationMeasurement {
                source,
                loaded: Err(e.to_string()),
            },
        ),
    }
}
