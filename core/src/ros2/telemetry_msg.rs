//! `tandem_msgs/msg/Telemetry`: the loop's per-tick record as one typed
//! ROS 2 message, field for field (docs/ros2/tandem_msgs/msg/Telemetry.msg
//! is its definition for a ROS 2 workspace; a test holds the two to the
//! same fields in the same order). Typed rather than a JSON string, so
//! `ros2 topic echo --field`, `rqt_plot` and a bag's readers see numbers;
//! the enums travel as their wire names (`running`, `sensor_stale`), as
//! in the REST records, and a missing age as NaN.

use serde::{Deserialize, Serialize};

use super::msgs::{Header, RosMessage};

/// One record of the loop (`tandem_core::telemetry::TelemetryRecord`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[allow(clippy::struct_excessive_bools)] // The record's own flags, one each.
pub struct Telemetry {
    /// The tick's time (Unix) and frame (`base_link`, {B}).
    pub header: Header,
    /// Grid index of the tick.
    pub seq: u64,
    /// The tick's scheduled time since the server started (s).
    pub t: f64,
    /// The dt the tick integrated over (s).
    pub dt: f64,
    /// The command v (m/s, m/s, rad/s) in {B}.
    pub v: [f64; 3],
    /// The person's wrench u_h (N, N, N·m) in {B}.
    pub u_h: [f64; 3],
    /// Chamber forces f_1..f_4 (N).
    pub f: [f64; 4],
    /// Margin f_m (N).
    pub f_m: f64,
    /// The chamber-force floor f_min (N).
    pub f_min: f64,
    /// Barrier potential W (J).
    pub w: f64,
    /// ∂W/∂f_m.
    pub dw_dfm: f64,
    /// BAP torque F_v,z (N·m).
    pub f_v: f64,
    /// Predicted chamber forces f̂ (N).
    pub f_hat: [f64; 4],
    /// Their margin f̂_m (N).
    pub f_hat_m: f64,
    /// Damping factor ζ.
    pub zeta: f64,
    /// Power v · u_h (W).
    pub power: f64,
    /// Energy E (J).
    pub energy: f64,
    /// Controller pose [x, y, θ] (m, m, rad).
    pub pose: [f64; 3],
    /// The robot's pose [x, y, θ] as the backend reports it.
    pub robot_pose: [f64; 3],
    /// The robot's body velocity (m/s, m/s, rad/s) in {B}.
    pub robot_velocity: [f64; 3],
    /// The control state after the tick (`idle`, `running`, `estopped`…).
    pub control: String,
    /// The tick's worst fault's name, empty when none.
    pub fault: String,
    /// The plausibility verdict the tick acted on (`accepted`,
    /// `rejected: jump f1`, `implausible: range p2`).
    pub verdict: String,
    /// The robot link (`up`, `down`…).
    pub robot_link: String,
    /// The sensor link.
    pub sensor_link: String,
    /// Damping mode in force.
    pub damping_mode: String,
    /// Which forces the barrier read (`paper`, `predictive`).
    pub bap_mode: String,
    /// BAP on.
    pub bap: bool,
    /// Shadow mode in force (the robot was sent the stand command).
    pub shadow: bool,
    /// The object has left the cup (latched by the supervisor).
    pub detached: bool,
    /// The backend's own detachment signal this tick.
    pub cup_detached: bool,
    /// f_m ≤ 0.
    pub barrier_violated: bool,
    /// A new sensor sample arrived for this tick.
    pub sample_fresh: bool,
    /// Age of the held sensor sample (s); NaN before the first.
    pub sample_age_s: f64,
    /// Age of the robot state seen (s); NaN before the first.
    pub state_age_s: f64,
    /// The last operator command the loop had processed.
    pub cmd_seq: u64,
    /// The command whose parameter set was in force.
    pub params_seq: u64,
    /// Grid periods skipped before this tick.
    pub skipped: u64,
    /// The latest e-stop press's number, 0 before the first.
    pub estop_seq: u64,
    /// Its source (`dashboard`, `ros2`…), empty before the first.
    pub estop_source: String,
}

impl RosMessage for Telemetry {
    const ROS_TYPE: &'static str = "tandem_msgs/msg/Telemetry";
    const TYPE_NAME: &'static str = "tandem_msgs::msg::dds_::Telemetry_";
}

/// The definition a ROS 2 workspace builds (`tandem_msgs`).
pub const TELEMETRY_MSG: &str = include_str!("../../../docs/ros2/tandem_msgs/msg/Telemetry.msg");

#[cfg(test)]
mod tests {
    use super::*;

    /// The field names of a `.msg` text, in order (comments and blank
    /// lines skipped; `type name`).
    fn msg_fields(text: &str) -> Vec<(String, String)> {
        text.lines()
            .map(|l| l.split('#').next().unwrap_or("").trim())
            .filter(|l| !l.is_empty())
            .map(|l| {
                let mut it = l.split_whitespace();
                let ty = it.next().unwrap_or("").to_owned();
                let name = it.next().unwrap_or("").to_owned();
                (ty, name)
            })
            .collect()
    }

    #[test]
    fn the_shipped_msg_has_the_structs_fields_in_order() {
        // serde_json keeps a struct's field order when writing it.
        let json = serde_json::to_string(&Telemetry::default()).expect("json");
        let value: serde_json::Value = serde_json::from_str(&json).expect("parse");
        let mut names: Vec<(usize, String)> = value
            .as_object()
            .expect("object")
            .keys()
            .map(|k| (json.find(&format!("\"{k}\":")).expect("key"), k.clone()))
            .collect();
        names.sort();
        let names: Vec<String> = names.into_iter().map(|(_, k)| k).collect();
        let fields = msg_fields(TELEMETRY_MSG);
        let msg_names: Vec<String> = fields.iter().map(|(_, n)| n.clone()).collect();
        assert_eq!(msg_names, names);
        // Types the struct's fields have, by the IDL's mapping.
        for (ty, name) in &fields {
            let v = &value[name.as_str()];
            let ok = match ty.as_str() {
                "std_msgs/Header" => v.is_object(),
                "float64" => v.is_number(),
                "uint64" => v.is_u64(),
                "bool" => v.is_boolean(),
                "string" => v.is_string(),
                t if t.starts_with("float64[") => {
                    let n: usize = t["float64[".len()..t.len() - 1].parse().expect("size");
                    v.as_array().is_some_and(|a| a.len() == n)
                }
                _ => false,
            };
            assert!(ok, "{ty} {name}: {v}");
        }
    }
}
