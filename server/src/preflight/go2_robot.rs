//! The Go2 link over its window, for `tandem doctor --backend go2`: the
//! real [`Go2Link`] opened as `serve` opens it, a stop (StopMove and zero
//! Moves, the only commands: nothing here moves the robot) every 2 ms,
//! every state drained. DDS needs discovery first: the window starts once
//! the first state came, or after [`DISCOVERY`] with none.

use std::time::{Duration, Instant};

use tandem_core::preflight::Go2RobotMeasurement;

use crate::links::go2::{Go2Command, Go2Link, Go2LinkConfig, Go2LinkError};

/// The command period, as the control loop's.
const PERIOD: Duration = Duration::from_millis(2);
/// Longest wait for the robot's first state before the window starts.
pub const DISCOVERY: Duration = Duration::from_secs(5);

fn stop_for(link: &mut Go2Link, until: Instant, done: impl Fn(&Go2Link) -> bool) {
    while Instant::now() < until && !done(link) {
        link.drain();
        link.send(Go2Command::Stop);
        std::thread::sleep(PERIOD);
    }
}

/// Opens the link, waits for discovery, sends only stops for `window` and
/// reports what came back. The link closes (with its StopMove) on return.
///
/// # Errors
/// RustDDS refused the participant or an endpoint.
pub fn measure(
    config: &Go2LinkConfig,
    network: String,
    window: Duration,
) -> Result<Go2RobotMeasurement, Go2LinkError> {
    let mut link = Go2Link::open(config)?;
    stop_for(&mut link, Instant::now() + DISCOVERY, |l| {
        l.latest().is_some() && l.health().report().api_version_ok
    });
    let before = link.health().report();
    stop_for(&mut link, Instant::now() + window, |_| false);
    let after = link.health().report();
    let latest = link
        .latest()
        .filter(|s| s.received_at.elapsed() < Duration::from_millis(100));
    let d = |x: u64, y: u64| y.saturating_sub(x);
    Ok(Go2RobotMeasurement {
        network,
        window_s: window.as_secs_f64(),
        states: d(before.states, after.states),
        foreign: d(before.foreign, after.foreign),
        repeated: d(before.repeated, after.repeated),
        api_version_ok: after.api_version_ok,
        reply_errors: d(before.reply_errors, after.reply_errors),
        last_reply_code: after.last_reply_code,
        error_code: latest.map(|s| s.error_code),
        mode: latest.map(|s| s.mode.0),
        standing: latest.is_some_and(|s| s.standing()),
    })
}
