//! The calibration a robot's trial records: the file `serve` loaded and
//! its content (JSON when it parses, else text), or the authors'
//! constants; nothing for the simulator.

use std::path::Path;

/// What the trial's metadata says of the calibration in force: `None` off
/// the robot; `file` is the one `serve` loaded (`None`: the authors'
/// constants).
#[must_use]
pub fn calibration_in_force(robot: bool, file: Option<&Path>) -> Option<serde_json::Value> {
    if !robot {
        return None;
    }
    let Some(path) = file else {
        return Some(serde_json::json!({"file": null, "constants": "the authors'"}));
    };
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let content =
        serde_json::from_str::<serde_json::Value>(&text).unwrap_or(serde_json::Value::String(text));
    Some(serde_json::json!({"file": path.display().to_string(), "content": content}))
}
