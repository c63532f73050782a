//! The Go2 sport service's verbs, topics, modes and limits as Unitree's
//! SDK2 names them (`go2/sport/sport_api.py`, `sport_client.py`), and the
//! one JSON parameter Tandem sends (`Move`'s `{"x", "y", "z"}`).

use serde::Deserialize;

use super::Go2Error;

/// Where a client's requests go.
pub const REQUEST_TOPIC: &str = "rt/api/sport/request";
/// Where the service's replies come back.
pub const RESPONSE_TOPIC: &str = "rt/api/sport/response";
/// The high-rate state.
pub const STATE_TOPIC: &str = "rt/sportmodestate";
/// The low-rate copy of the state.
pub const LOW_RATE_STATE_TOPIC: &str = "rt/lf/sportmodestate";
/// What api 1 answers (`SPORT_API_VERSION`).
pub const API_VERSION: &str = "1.0.0.1";

/// A sport api id (`SPORT_API_ID_*`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ApiId(pub i64);

impl ApiId {
    /// The service's api version (every SDK client asks it first).
    pub const VERSION: Self = Self(1);
    /// Damp: motors soft, the robot sinks.
    pub const DAMP: Self = Self(1001);
    /// Stand, balancing, ready to walk.
    pub const BALANCE_STAND: Self = Self(1002);
    /// Stop walking now (velocity to zero).
    pub const STOP_MOVE: Self = Self(1003);
    /// Stand up (joints locked).
    pub const STAND_UP: Self = Self(1004);
    /// Lie down.
    pub const STAND_DOWN: Self = Self(1005);
    /// Recover from a fall to standing.
    pub const RECOVERY_STAND: Self = Self(1006);
    /// Walk at a body velocity, sent without a reply.
    pub const MOVE: Self = Self(1008);

    /// The SDK's name of the api, for logs and errors.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self.0 {
            1 => "ApiVersion",
            1001 => "Damp",
            1002 => "BalanceStand",
            1003 => "StopMove",
            1004 => "StandUp",
            1005 => "StandDown",
            1006 => "RecoveryStand",
            1008 => "Move",
            _ => "unknown",
        }
    }
}

/// The SDK's error codes (`rpc/internal.py`), for what a reply says.
#[must_use]
pub fn error_text(code: i32) -> &'static str {
    match code {
        0 => "ok",
        3102 => "client send failed",
        3103 => "api not registered",
        3104 => "client timed out",
        3105 => "api id mismatch",
        3203 => "api not implemented",
        3204 => "bad parameter",
        3205..=3207 => "lease refused",
        4201 => "sport server overtime",
        4202 => "sport server not initialised",
        _ => "unknown error",
    }
}

/// The `mode` byte of a `SportModeState_` (Unitree's sport-mode table).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Mode(pub u8);

impl Mode {
    /// 0: idle, the default stand.
    pub const IDLE: Self = Self(0);
    /// 1: balance stand.
    pub const BALANCE_STAND: Self = Self(1);
    /// 2: pose.
    pub const POSE: Self = Self(2);
    /// 3: locomotion (walking, or marking time at zero velocity).
    pub const LOCOMOTION: Self = Self(3);
    /// 5: lying down.
    pub const LIE_DOWN: Self = Self(5);
    /// 6: joints locked.
    pub const JOINT_LOCK: Self = Self(6);
    /// 7: damping.
    pub const DAMPING: Self = Self(7);
    /// 8: recovering to stand.
    pub const RECOVERY_STAND: Self = Self(8);

    /// On its feet, balancing or walking, and still within
    /// [`crate::go1::STILL_SPEED`]: what leaving shadow mode for live asks
    /// for, as with the Go1. Lying down, damping or recovering is not.
    #[must_use]
    pub fn standing(self, velocity: [f32; 3], yaw_speed: f32) -> bool {
        let limit = crate::go1::STILL_SPEED;
        let still = velocity[0].hypot(velocity[1]) <= limit && yaw_speed.abs() <= limit;
        matches!(self, Self::IDLE | Self::BALANCE_STAND | Self::LOCOMOTION) && still
    }
}

/// `Move`'s forward limits (m/s), Unitree's documented range.
pub const VX_RANGE_M_PER_S: (f32, f32) = (-2.5, 3.8);
/// `Move`'s lateral limit (m/s).
pub const VY_MAX_M_PER_S: f32 = 1.0;
/// `Move`'s yaw-rate limit (rad/s).
pub const YAW_SPEED_MAX_RAD_PER_S: f32 = 4.0;

/// A body velocity clamped to the Go2's `Move` limits, as the Go1's
/// `HighCmd::walk` clamps to its own; a non-finite component is 0.
#[must_use]
pub fn clamp_move(velocity: [f64; 3]) -> [f32; 3] {
    // f32 is what the robot's parser keeps
    let [vx, vy, wz] = velocity.map(|x| if x.is_finite() { x as f32 } else { 0.0 });
    [
        vx.clamp(VX_RANGE_M_PER_S.0, VX_RANGE_M_PER_S.1),
        vy.clamp(-VY_MAX_M_PER_S, VY_MAX_M_PER_S),
        wz.clamp(-YAW_SPEED_MAX_RAD_PER_S, YAW_SPEED_MAX_RAD_PER_S),
    ]
}

/// `Move`'s parameter as the SDK's `json.dumps` writes it,
/// `{"x": vx, "y": vy, "z": wz}`, each value clamped ([`clamp_move`]).
#[must_use]
pub fn move_parameter(velocity: [f64; 3]) -> String {
    let [vx, vy, wz] = clamp_move(velocity);
    // `{:?}` keeps a decimal point (`0.0`, not `0`), as Python's repr.
    format!("{{\"x\": {vx:?}, \"y\": {vy:?}, \"z\": {wz:?}}}")
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MoveJson {
    x: f64,
    y: f64,
    z: f64,
}

/// Reads `Move`'s parameter (the stand-in's side of the service).
///
/// # Errors
/// [`Go2Error::BadParameter`] for anything but an object with three finite
/// numbers `x`, `y`, `z` (the service's code 3204).
pub fn parse_move(parameter: &str) -> Result<[f64; 3], Go2Error> {
    // serde would read a struct from a JSON array too; the service's is an object.
    if !parameter.trim_start().starts_with('{') {
        return Err(Go2Error::BadParameter {
            api: "Move",
            rule: "must be a JSON object {\"x\", \"y\", \"z\"}".into(),
        });
    }
    let m: MoveJson = serde_json::from_str(parameter).map_err(|e| Go2Error::BadParameter {
        api: "Move",
        rule: e.to_string(),
    })?;
    let v = [m.x, m.y, m.z];
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(Go2Error::BadParameter {
            api: "Move",
            rule: "x, y and z must be finite".into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn move_parameter_reads_back_clamped() {
        let p = move_parameter([0.25, -0.1, 0.5]);
        assert_eq!(p, r#"{"x": 0.25, "y": -0.1, "z": 0.5}"#);
        let back = parse_move(&p).expect("parses");
        assert!((back[0] - 0.25).abs() < 1e-6 && (back[2] - 0.5).abs() < 1e-6);
        let far = parse_move(&move_parameter([9.0, -9.0, f64::NAN])).expect("parses");
        assert!((far[0] - 3.8).abs() < 1e-6, "{far:?}");
        assert!((far[1] + 1.0).abs() < 1e-6, "{far:?}");
        assert!(far[2].abs() < 1e-12, "NaN reads 0: {far:?}");
        assert_eq!(
            move_parameter([0.0; 3]),
            r#"{"x": 0.0, "y": 0.0, "z": 0.0}"#
        );
    }

    #[test]
    fn bad_move_parameters_name_the_rule() {
        for bad in [
            "",
            "{}",
            r#"{"x": 1, "y": 0}"#,
            r#"{"x": 1, "y": 0, "z": 0, "w": 1}"#,
            "[1,2,3]",
        ] {
            let e = parse_move(bad).expect_err(bad).to_string();
            assert!(e.contains("Move"), "{bad}: {e}");
        }
    }

    #[test]
    fn standing_is_on_its_feet_and_still() {
        assert!(Mode::BALANCE_STAND.standing([0.0; 3], 0.0));
        assert!(Mode::LOCOMOTION.standing([0.01, 0.0, 0.0], 0.0));
        assert!(!Mode::LOCOMOTION.standing([0.3, 0.0, 0.0], 0.0));
        assert!(!Mode::DAMPING.standing([0.0; 3], 0.0));
        assert!(!Mode::LIE_DOWN.standing([0.0; 3], 0.0));
        assert_eq!(ApiId::MOVE.name(), "Move");
        assert_eq!(error_text(3204), "bad parameter");
    }
}
