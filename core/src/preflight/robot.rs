//! The robot link's checks (DESIGN §5): states arrive from the configured
//! address and port, pass their CRC, come fresh at the robot's rate, decode
//! to a plausible state, and show the robot takes Tandem's stand command.

use super::{fail, fraction, pass, skipped, verdict};
use crate::protocol::preflight::PreflightCheck;

/// How long the robot is listened to, s.
pub const ROBOT_WINDOW_S: f64 = 2.0;
/// Fewest fresh good HighStates per second: the robot sends ~500 Hz
/// (one per 2 ms command); below 400 the loop would hold stale states.
pub const ROBOT_RATE_MIN_HZ: f64 = 400.0;
/// Largest share of CRC errors among the robot's datagrams: a few in a
/// hundred means a bad cable, a switch, or a peer sealing its states
/// another way.
pub const CRC_ERROR_LIMIT: f64 = 0.01;
/// Lowest battery charge a session should start on, percent.
pub const ROBOT_BATTERY_MIN_PERCENT: u8 = 20;

/// What the robot link saw over its window (counter deltas).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotMeasurement {
    /// The robot's address and port, as configured.
    pub addr: String,
    /// The window, s.
    pub window_s: f64,
    /// Stand commands sent.
    pub sent: u64,
    /// Datagrams from the robot's address and port.
    pub received: u64,
    /// Of those, good and fresh HighStates.
    pub good: u64,
    /// Of those, a bad CRC.
    pub crc_errors: u64,
    /// Of those, a wrong length or head.
    pub malformed: u64,
    /// Good states that repeated a recent one (not a live robot).
    pub repeated: u64,
    /// Datagrams from any other address or port.
    pub foreign: u64,
    /// The CRC form of the good states (`encrypted`, `plain`).
    pub crc_form: Option<String>,
    /// The mode byte of the last good state.
    pub mode: Option<u8>,
    /// Its battery charge (`bms.SOC`), percent; 0 reads as not reported.
    pub battery_percent: Option<u8>,
    /// The mode byte of the stand command sent.
    pub commanded_mode: u8,
    /// The `levelFlag` the commands carried.
    pub level_flag: u8,
}

/// The robot's checks, in order.
pub(super) fn checks(m: &RobotMeasurement) -> Vec<PreflightCheck> {
    let mut out = Vec::with_capacity(5);
    let link_limit = format!("HighStates from {} (only)", m.addr);
    if m.received == 0 {
        let hint = if m.foreign > 0 {
            format!(
                "{} datagrams came from another address or port: give the robot's with --robot (the Go1 replies from 8082), or remove the NAT in between",
                m.foreign
            )
        } else {
            "nothing came back: is the robot on and in high-level mode, the cable in, the host on 192.168.123.0/24, --robot right, and no other program holding the robot?".to_owned()
        };
        out.push(fail(
            "robot_link",
            format!("0 replies to {} commands in {:.1} s", m.sent, m.window_s),
            link_limit,
            hint,
        ));
        for (name, limit) in [
            ("robot_crc", crc_limit()),
            ("robot_rate", rate_limit()),
            ("robot_state", state_limit()),
            ("robot_mode", mode_limit(m)),
        ] {
            out.push(skipped(name, limit, "robot_link"));
        }
        return out;
    }
    out.push(pass(
        "robot_link",
        format!(
            "{} replies to {} commands, {} foreign",
            m.received, m.sent, m.foreign
        ),
        link_limit,
    ));
    let bad = fraction(m.crc_errors, m.received);
    let form = m.crc_form.as_deref().unwrap_or("none good");
    out.push(verdict(
        "robot_crc",
        bad <= CRC_ERROR_LIMIT,
        format!(
            "{} of {} bad ({:.1} %); good ones {form}",
            m.crc_errors,
            m.received,
            bad * 100.0
        ),
        crc_limit(),
        "states arrive spoiled: check the cable and the switch; a peer that is not a Go1 (an SDK program) may seal states another way".to_owned(),
    ));
    #[allow(clippy::cast_precision_loss)] // counts far below 2^52
    let rate_hz = if m.window_s > 0.0 {
        m.good as f64 / m.window_s
    } else {
        0.0
    };
    let rate_hint = if m.repeated > 0 {
        format!(
            "{} states repeated earlier ones (a frozen robot or a replay): restart the robot",
            m.repeated
        )
    } else {
        "too few fresh states: a busy network (Wi-Fi instead of the cable?), a robot that answers slowly, or spoiled states".to_owned()
    };
    out.push(verdict(
        "robot_rate",
        rate_hz >= ROBOT_RATE_MIN_HZ,
        format!("{rate_hz:.0} Hz of fresh good states"),
        rate_limit(),
        rate_hint,
    ));
    let Some(mode) = m.mode else {
        out.push(skipped("robot_state", state_limit(), "robot_crc"));
        out.push(skipped("robot_mode", mode_limit(m), "robot_crc"));
        return out;
    };
    let battery = m.battery_percent.filter(|b| *b > 0);
    let battery_text = battery.map_or_else(|| "not reported".to_owned(), |b| format!("{b} %"));
    out.push(verdict(
        "robot_state",
        battery.is_none_or(|b| b >= ROBOT_BATTERY_MIN_PERCENT),
        format!("mode {mode}, battery {battery_text}"),
        state_limit(),
        "charge or change the battery before a session".to_owned(),
    ));
    let other_flag = if m.level_flag == 0 { 0xEE } else { 0x00 };
    out.push(verdict(
        "robot_mode",
        mode == m.commanded_mode,
        format!(
            "reports mode {mode} after the stand command (mode {}, levelFlag {:#04X})",
            m.commanded_mode, m.level_flag
        ),
        mode_limit(m),
        format!(
            "the robot does not take Tandem's commands: likely fix `--level-flag {other_flag:#04X}` (non-EDU firmware wants 0x00); else release it from the remote or another SDK program"
        ),
    ));
    out
}

fn crc_limit() -> String {
    format!("≤ {:.0} % CRC errors", CRC_ERROR_LIMIT * 100.0)
}

fn rate_limit() -> String {
    format!("≥ {ROBOT_RATE_MIN_HZ:.0} Hz over {ROBOT_WINDOW_S:.0} s")
}

fn state_limit() -> String {
    format!("decodes; battery ≥ {ROBOT_BATTERY_MIN_PERCENT} % where reported")
}

fn mode_limit(m: &RobotMeasurement) -> String {
    format!("mode {} (the stand command's)", m.commanded_mode)
}
