//! The Go2 link's checks: states arrive on `rt/sportmodestate` from one
//! writer, fresh (their stamp moves) at the robot's rate; the sport
//! service answers Tandem's calls; the state reports no error and a
//! robot standing still on its feet.

use super::{fail, pass, skipped, verdict};
use crate::protocol::preflight::PreflightCheck;

/// Fewest fresh states per second. The SDK's own stand-in publishes
/// 500 Hz; the real robot's rate is not documented, and the loop needs a
/// state fresher than 100 ms on every tick: below 100 Hz it would act on
/// states several ticks old.
pub const GO2_RATE_MIN_HZ: f64 = 100.0;

/// What the Go2 link saw over its window (counter deltas, last state).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Go2RobotMeasurement {
    /// The DDS domain, and the interface if one was named.
    pub network: String,
    /// The window, s.
    pub window_s: f64,
    /// Fresh states from the robot's writer.
    pub states: u64,
    /// States from other writers.
    pub foreign: u64,
    /// States whose stamp did not move.
    pub repeated: u64,
    /// The sport service answered the api version call (ever).
    pub api_version_ok: bool,
    /// Replies with a non-zero code in the window.
    pub reply_errors: u64,
    /// The last reply's code.
    pub last_reply_code: Option<i64>,
    /// The last state's error code.
    pub error_code: Option<u32>,
    /// The last state's mode byte.
    pub mode: Option<u8>,
    /// The last state shows the robot standing still on its feet.
    pub standing: bool,
}

/// The Go2's checks, in order: `robot_link`, `robot_rate`,
/// `robot_service`, `robot_state`, `robot_mode`.
pub(super) fn checks(m: &Go2RobotMeasurement) -> Vec<PreflightCheck> {
    let mut out = Vec::with_capacity(5);
    let link_limit = format!(
        "SportModeState on rt/sportmodestate, {}, one writer",
        m.network
    );
    if m.states == 0 {
        let hint = if m.foreign + m.repeated > 0 {
            format!(
                "{} states came from another writer and {} repeated: another robot or a stand-in on this domain? Give each its own --domain",
                m.foreign, m.repeated
            )
        } else {
            "no state: is the robot on, its sport service up, the cable in, the host on 192.168.123.0/24 with --interface naming that port, and multicast allowed there?".to_owned()
        };
        out.push(fail(
            "robot_link",
            format!("0 states in {:.1} s", m.window_s),
            link_limit,
            hint,
        ));
        for (name, limit) in [
            ("robot_rate", rate_limit()),
            ("robot_service", service_limit()),
            ("robot_state", state_limit()),
            ("robot_mode", mode_limit()),
        ] {
            out.push(skipped(name, limit, "robot_link"));
        }
        return out;
    }
    out.push(pass(
        "robot_link",
        format!("{} states, {} foreign", m.states, m.foreign),
        link_limit,
    ));
    #[allow(clippy::cast_precision_loss)] // counts far below 2^52
    let rate_hz = if m.window_s > 0.0 {
        m.states as f64 / m.window_s
    } else {
        0.0
    };
    out.push(verdict(
        "robot_rate",
        rate_hz >= GO2_RATE_MIN_HZ,
        format!("{rate_hz:.0} fresh states/s ({} repeated)", m.repeated),
        rate_limit(),
        "too few fresh states: Wi-Fi instead of the cable, a busy network, or a publisher that repeats its stamp".to_owned(),
    ));
    out.push(verdict(
        "robot_service",
        m.api_version_ok && m.reply_errors == 0,
        format!(
            "api version {}, {} error replies (last code {})",
            if m.api_version_ok { "answered" } else { "not answered" },
            m.reply_errors,
            m.last_reply_code.map_or("none".to_owned(), |c| c.to_string())
        ),
        service_limit(),
        "the sport service does not answer on rt/api/sport/response: the robot in Unitree's low-level mode, or its sport service down (restart the robot)".to_owned(),
    ));
    out.push(verdict(
        "robot_state",
        m.error_code == Some(0),
        format!(
            "error code {}",
            m.error_code.map_or("none".to_owned(), |c| c.to_string())
        ),
        state_limit(),
        "the robot reports an error: read it in Unitree's app, clear it, and run again".to_owned(),
    ));
    out.push(verdict(
        "robot_mode",
        m.standing,
        format!(
            "mode {}",
            m.mode.map_or("none".to_owned(), |c| c.to_string())
        ),
        mode_limit(),
        "stand the robot up with its remote (balance stand) and keep it still".to_owned(),
    ));
    out
}

fn rate_limit() -> String {
    format!("≥ {GO2_RATE_MIN_HZ:.0} fresh states/s")
}

fn service_limit() -> String {
    "the sport service answers (api version, StopMove code 0)".to_owned()
}

fn state_limit() -> String {
    "error code 0".to_owned()
}

fn mode_limit() -> String {
    "standing still: mode 0, 1 or 3 and not moving".to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn healthy() -> Go2RobotMeasurement {
        Go2RobotMeasurement {
            network: "DDS domain 0".into(),
            window_s: 3.0,
            states: 1500,
            api_version_ok: true,
            last_reply_code: Some(0),
            error_code: Some(0),
            mode: Some(1),
            standing: true,
            ..Go2RobotMeasurement::default()
        }
    }

    #[test]
    fn a_healthy_go2_passes_every_check() {
        let c = checks(&healthy());
        let names: Vec<_> = c.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "robot_link",
                "robot_rate",
                "robot_service",
                "robot_state",
                "robot_mode"
            ]
        );
        assert!(c.iter().all(|c| c.ok), "{c:?}");
    }

    #[test]
    fn each_fault_fails_its_own_check() {
        let silent = checks(&Go2RobotMeasurement {
            states: 0,
            foreign: 40,
            ..healthy()
        });
        assert!(
            !silent[0].ok && silent[0].hint.contains("--domain"),
            "{silent:?}"
        );
        assert!(
            silent[1..]
                .iter()
                .all(|c| !c.ok && c.hint.contains("robot_link"))
        );
        let cases: [(Go2RobotMeasurement, &str); 4] = [
            (
                Go2RobotMeasurement {
                    states: 30,
                    ..healthy()
                },
                "robot_rate",
            ),
            (
                Go2RobotMeasurement {
                    api_version_ok: false,
                    ..healthy()
                },
                "robot_service",
            ),
            (
                Go2RobotMeasurement {
                    error_code: Some(4201),
                    ..healthy()
                },
                "robot_state",
            ),
            (
                Go2RobotMeasurement {
                    standing: false,
                    mode: Some(7),
                    ..healthy()
                },
                "robot_mode",
            ),
        ];
        for (m, name) in cases {
            let failed: Vec<_> = checks(&m).into_iter().filter(|c| !c.ok).collect();
            assert_eq!(failed.len(), 1, "{name}: {failed:?}");
            assert_eq!(failed[0].name, name);
        }
    }
}
