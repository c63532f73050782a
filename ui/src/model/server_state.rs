//! What `GET /api/state` says: the protocol's typed reply
//! ([`StateReply`], the type the server writes — no key is
//! guessed), and the lines the status panel shows from it. Fields a later
//! server adds are ignored until the contract names them.

use tandem_core::params::Params;
use tandem_core::protocol::state::{LagReport, LagWarning, StateReply};

/// The parts of the server's state the dashboard shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServerState {
    /// Backend name (`sim`, `go1`).
    pub backend: Option<String>,
    /// Control state (`idle`, `running`, `estopped`, `detached`), or why
    /// it is unknown.
    pub control: Option<String>,
    /// The parameters in force.
    pub params: Option<Params>,
    /// Link health, one `(name, status)` per line.
    pub links: Vec<(String, String)>,
    /// Loop statistics, one `(name, value)` per line: the figures an
    /// operator watches, read from the typed reply.
    pub loop_stats: Vec<(String, String)>,
    /// The whole reply.
    pub reply: Option<StateReply>,
}

impl ServerState {
    /// The lines of a typed reply.
    #[must_use]
    pub fn from_reply(reply: StateReply) -> Self {
        let l = &reply.loop_stats;
        let us = |x: f64| format!("{x:.1} µs");
        let realtime = match (l.realtime.fifo_priority, l.realtime.memory_locked) {
            (Some(p), true) => format!("FIFO {p}, memory locked"),
            (Some(p), false) => format!("FIFO {p}"),
            (None, true) => "memory locked".to_owned(),
            (None, false) => "none".to_owned(),
        };
        let loop_stats = vec![
            ("period".to_owned(), us(l.period_us)),
            ("ticks".to_owned(), l.stats.ticks.to_string()),
            ("overruns".to_owned(), l.stats.overruns.to_string()),
            ("lateness p99".to_owned(), us(l.stats.lateness.p99_us)),
            ("lateness max".to_owned(), us(l.stats.lateness.max_us)),
            ("work p99".to_owned(), us(l.stats.work.p99_us)),
            (
                "telemetry dropped".to_owned(),
                l.stats.telemetry_dropped.to_string(),
            ),
            ("realtime".to_owned(), realtime),
        ];
        Self {
            backend: Some(reply.backend.as_str().to_owned()),
            control: Some(reply.control.as_str().to_owned()),
            params: Some(reply.params),
            links: vec![
                ("robot".into(), reply.links.robot.as_str().to_owned()),
                ("sensor".into(), reply.links.sensor.as_str().to_owned()),
            ],
            loop_stats,
            reply: Some(reply),
        }
    }
}

/// The measured lag against τ̂ in words, and whether it is a warning
/// (`GET /api/state` → `lag`).
#[must_use]
pub fn lag_line(lag: &LagReport) -> (String, bool) {
    let measured = lag
        .measured_s
        .map_or("not measured yet (turn the robot)".to_owned(), |m| {
            format!("{:.0} ms", m * 1e3)
        });
    let versus = format!(
        "robot lag {measured}, τ̂ {:.0} ms (±{:.0} ms)",
        lag.tau_hat_s * 1e3,
        lag.tolerance_s * 1e3
    );
    match lag.warning {
        None => (versus, false),
        Some(LagWarning::TauHatTooShort) => (
            format!("{versus}: τ̂ too short, the barrier predicts too little; set τ̂ to the lag"),
            true,
        ),
        Some(LagWarning::TauHatTooLong) => (format!("{versus}: τ̂ longer than the lag"), true),
        Some(LagWarning::NotTracking) => (
            format!("{versus}: the robot's yaw rate does not follow the command"),
            true,
        ),
    }
}

/// An age in ms, or a dash before the first.
#[must_use]
pub fn age_text(age_s: Option<f64>) -> String {
    age_s.map_or("–".to_owned(), |a| format!("{:.1} ms", a * 1e3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lag_line_warns_only_with_a_warning() {
        let mut lag = LagReport {
            tau_hat_s: 0.1,
            tolerance_s: 0.025,
            ..LagReport::default()
        };
        let (text, warn) = lag_line(&lag);
        assert!(!warn && text.contains("not measured yet"), "{text}");
        lag.measured_s = Some(0.3);
        lag.warning = Some(LagWarning::TauHatTooShort);
        let (text, warn) = lag_line(&lag);
        assert!(warn, "{text}");
        assert!(
            text.contains("robot lag 300 ms, τ̂ 100 ms (±25 ms)"),
            "{text}"
        );
        assert!(text.contains("too short"), "{text}");
        assert_eq!(age_text(None), "–");
        assert_eq!(age_text(Some(0.0215)), "21.5 ms");
    }
}
