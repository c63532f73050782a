//! What `GET /api/state` says: the protocol's typed reply
//! ([`StateReply`], the type the server writes — no key is
//! guessed), and the lines the status panel shows from it. Fields a later
//! server adds are ignored until the contract names them.

use tandem_core::params::Params;
use tandem_core::protocol::state::StateReply;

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
