//! The calibration a robot's trial records: the file `serve` loaded and
//! its content (JSON when it parses, else text), or the authors'
//! constants; nothing for the simulator.

use crate::config::{BackendKind, ServerConfig};

/// What the trial's metadata says of the calibration in force.
#[must_use]
pub fn calibration_in_force(kind: BackendKind, config: &ServerConfig) -> Option<serde_json::Value> {
    let file = match kind {
        BackendKind::Sim => return None,
        BackendKind::Go1 => &config.go1.calibration,
        BackendKind::Go2 => &config.go2.calibration,
        BackendKind::Ros2 => &config.ros2_base.calibration,
    };
    let Some(path) = file else {
        return Some(serde_json::json!({"file": null, "constants": "the authors'"}));
    };
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let content =
        serde_json::from_str::<serde_json::Value>(&text).unwrap_or(serde_json::Value::String(text));
    Some(serde_json::json!({"file": path.display().to_string(), "content": content}))
}
