//! The robot link over its window: the real [`Go1Link`] bound as `serve`
//! binds it, the configured stand command sent every 2 ms (the only
//! command: nothing here moves the robot), every state drained.

use std::time::{Duration, Instant};

use tandem_core::go1::CrcForm;
use tandem_core::preflight::RobotMeasurement;

use crate::links::go1_udp::{Go1Link, Go1LinkConfig, Go1LinkError};

/// The command period, as the control loop's.
const PERIOD: Duration = Duration::from_millis(2);

/// Binds the link, sends the stand command every 2 ms for `window` and
/// reports what came back. The socket is closed on return.
///
/// # Errors
/// The local port could not be bound.
pub fn measure(config: &Go1LinkConfig, window: Duration) -> Result<RobotMeasurement, Go1LinkError> {
    let mut link = Go1Link::bind(config)?;
    let stand = link.stand_cmd();
    let start = Instant::now();
    let mut deadline = start;
    while deadline.saturating_duration_since(start) < window {
        link.send(&stand);
        link.drain(Instant::now());
        deadline += PERIOD;
        // Absolute deadlines: a late wake-up sends the next command at
        // once, so the rate asked of the robot stays 500 Hz on average.
        let now = Instant::now();
        if deadline > now {
            std::thread::sleep(deadline - now);
        }
    }
    // The last replies are on their way: a short grace, no more commands.
    std::thread::sleep(Duration::from_millis(10));
    let now = Instant::now();
    link.drain(now);
    let h = link.health(now);
    let latest = link.latest();
    Ok(RobotMeasurement {
        addr: config.robot_addr.to_string(),
        window_s: window.as_secs_f64(),
        sent: h.sent,
        received: h.received,
        good: h.good,
        crc_errors: h.crc_errors,
        malformed: h.bad_length + h.bad_head,
        repeated: h.repeated,
        foreign: h.foreign,
        crc_form: latest.map(|s| crc_name(s.crc_form).to_owned()),
        mode: latest.map(|s| s.mode.0),
        battery_percent: latest.map(|s| s.battery_percent),
        commanded_mode: stand.mode.0,
        level_flag: config.level_flag,
    })
}

/// The wire name of a CRC form (as `GET /api/state` writes it).
#[must_use]
pub fn crc_name(form: CrcForm) -> &'static str {
    match form {
        CrcForm::Plain => "plain",
        CrcForm::Encrypted => "encrypted",
    }
}
