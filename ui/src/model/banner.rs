//! The state banner: one large, colour-coded word for where the
//! controller stands, what clears a latch, and which controls the
//! transition table allows now. Pure: it reads the live side ([`Live`]),
//! the last state read and the parameters, and draws nothing, so every
//! state is tested without a window.
//!
//! The banner trusts only what is fresh: with the telemetry socket down,
//! or no record for [`STALE_AFTER_S`], it says DISCONNECTED or STALE and
//! every control but E-STOP is off (an e-stop is always sent: the REST
//! route may still reach the server when the socket does not).

use tandem_core::control::{ControlMode, ControlRequest, EstopPress, EstopSource, transition};
use tandem_core::params::Params;
use tandem_core::protocol::control::AutomationReply;
use tandem_core::protocol::state::{SimPerson, SimReport};

use crate::model::control::ControlAction;
use crate::model::live::Live;
use crate::model::server_state::ServerState;

/// With the socket open, no telemetry for this long (app time, s) makes
/// everything shown stale. The server sends a batch at least every 20 ms;
/// a browser drawing 2 frames/s still sees one each frame.
pub const STALE_AFTER_S: f64 = 1.0;

/// The banner's states, most urgent first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BannerKind {
    /// The server refused the token (HTTP 401) or the page has none.
    NoToken,
    /// No telemetry connection.
    Disconnected,
    /// Connected, but no telemetry for [`STALE_AFTER_S`].
    Stale,
    /// E-stop latched.
    Estopped,
    /// The object left the cup (latched).
    Detached,
    /// Idle while the command still ramps to zero.
    Stopping,
    /// The admittance law drives the robot.
    Running,
    /// The operator drives the robot with the deadman.
    Manual,
    /// Idle, standing still.
    Idle,
}

impl BannerKind {
    /// The word on the banner (also the probe's `banner`).
    #[must_use]
    pub fn word(self) -> &'static str {
        match self {
            Self::NoToken => "NO TOKEN",
            Self::Disconnected => "DISCONNECTED",
            Self::Stale => "STALE",
            Self::Estopped => "E-STOPPED",
            Self::Detached => "DETACHED",
            Self::Stopping => "STOPPING",
            Self::Running => "RUNNING",
            Self::Manual => "MANUAL DRIVE",
            Self::Idle => "IDLE",
        }
    }

    /// Whether what the panels show is live (controls on, values fresh).
    #[must_use]
    pub fn is_live(self) -> bool {
        !matches!(self, Self::NoToken | Self::Disconnected | Self::Stale)
    }

    /// The state of the `live` side at app time `now_s`.
    #[must_use]
    pub fn of(live: &Live, now_s: f64) -> Self {
        if live.auth_refused {
            return Self::NoToken;
        }
        if !live.feed.is_connected() {
            return Self::Disconnected;
        }
        if live
            .telemetry_age_s(now_s)
            .is_none_or(|age| age > STALE_AFTER_S)
        {
            return Self::Stale;
        }
        let Some(r) = live.latest.as_ref() else {
            return Self::Stale;
        };
        match r.control {
            ControlMode::Estopped => Self::Estopped,
            ControlMode::Detached => Self::Detached,
            ControlMode::Running => Self::Running,
            ControlMode::Manual => Self::Manual,
            ControlMode::Idle if r.v.iter().any(|v| v.abs() > 1e-9) => Self::Stopping,
            ControlMode::Idle => Self::Idle,
        }
    }
}

/// What the banner says.
#[derive(Debug, Clone, PartialEq)]
pub struct Banner {
    /// Its state.
    pub kind: BannerKind,
    /// The line under the word: what it means and what clears it.
    pub detail: String,
}

impl Banner {
    /// The banner of the `live` side at app time `now_s`; the last state
    /// read (`server`) names a latched e-stop no record has named, the
    /// parameters say how the law runs.
    #[must_use]
    pub fn of(live: &Live, server: &ServerState, params: &Params, now_s: f64) -> Self {
        let kind = BannerKind::of(live, now_s);
        let detail = match kind {
            BannerKind::NoToken => {
                "the server wants its token: open the URL `tandem serve` printed \
                 (http://HOST:PORT/?token=…), or pass --token to `tandem ui`"
                    .to_owned()
            }
            BannerKind::Disconnected => format!(
                "no telemetry: {}; every value shown is old, controls are off (E-STOP still sends)",
                live.feed.summary(now_s)
            ),
            BannerKind::Stale => match live.telemetry_age_s(now_s) {
                Some(age) => format!(
                    "no telemetry for {age:.1} s; every value shown is old, controls are off"
                ),
                None => "no telemetry yet; controls are off until it comes".to_owned(),
            },
            BannerKind::Estopped => estop_detail(shown_estop(live, server)),
            BannerKind::Detached => {
                "the object left the cup: zero velocity, latched; Reset clears it, then Start"
                    .to_owned()
            }
            BannerKind::Stopping => "ramping the command to zero, then idle".to_owned(),
            BannerKind::Running => {
                let p = params;
                format!(
                    "the admittance law drives the robot; BAP {}, damping {}",
                    if p.bap { "on" } else { "off" },
                    p.damping_mode.as_str()
                )
            }
            BannerKind::Manual => {
                "the operator drives the robot while the deadman is held; releasing it \
                 (or losing the link) ramps to a stop"
                    .to_owned()
            }
            BannerKind::Idle => "standing still; Start follows the person".to_owned(),
        };
        Self { kind, detail }
    }
}

/// The latest e-stop press: the newest record's, else the state's.
fn shown_estop(live: &Live, server: &ServerState) -> Option<EstopPress> {
    live.latest.and_then(|r| r.estop).or_else(|| {
        let e = server.reply.as_ref()?.estop?;
        Some(EstopPress {
            seq: e.seq,
            source: e.source,
        })
    })
}

fn estop_detail(press: Option<EstopPress>) -> String {
    match press {
        Some(p) => format!(
            "latched: e-stop #{} pressed by {}; Reset (confirming #{}) clears it, \
             then Start runs again",
            p.seq,
            p.source.as_str(),
            p.seq
        ),
        None => "latched; Reset clears it, then Start runs again".to_owned(),
    }
}

/// Whether `action` may be sent now, judged on the `live` side at app time
/// `now_s`: `Err` holds why not, for the button's tooltip. E-STOP is
/// always allowed.
///
/// # Errors
/// The reason the button is off: stale or missing state, or the rule the
/// transition table (`tandem_core::control::transition`) refuses it by.
pub fn availability(live: &Live, now_s: f64, action: ControlAction) -> Result<(), String> {
    if action == ControlAction::Estop {
        return Ok(());
    }
    let kind = BannerKind::of(live, now_s);
    if !kind.is_live() {
        return Err(format!(
            "{}: the state is unknown",
            kind.word().to_lowercase()
        ));
    }
    let Some(r) = live.latest.as_ref() else {
        return Err("no telemetry yet".to_owned());
    };
    let latest = r.estop.map(|p| p.seq);
    let request = match action {
        ControlAction::Start => ControlRequest::Start,
        ControlAction::Stop => return Ok(()), // always safe: ramps to zero
        ControlAction::Reset { .. } => ControlRequest::Reset { estop: latest },
        ControlAction::Manual => ControlRequest::Manual,
        ControlAction::Estop => ControlRequest::Estop(EstopPress {
            seq: 0,
            source: EstopSource::Dashboard,
        }),
    };
    match transition(r.control, request, latest) {
        Err(refused) => Err(refused.rule().to_owned()),
        Ok(ControlMode::Running) if r.control == ControlMode::Running => {
            Err("already running".to_owned())
        }
        Ok(_) => Ok(()),
    }
}

/// The banner's line while a script may start the robot: the operator
/// armed automation and no e-stop has been pressed since. `None` where
/// nothing needs saying (disarmed, or the simulator, which needs no arming).
#[must_use]
pub fn automation_line(automation: Option<&AutomationReply>) -> Option<String> {
    let a = automation?;
    (a.armed && a.required).then(|| {
        "automation: armed — a script may start the robot until the next e-stop".to_owned()
    })
}

/// One line on the simulated person: who moves the object's end and how
/// far the script is (sim only; `None` on the robot or before the first
/// state reply). A scripted person who is already moving while the robot
/// is not running (launched before Start) is said plainly: the load grows
/// while the robot stands, and a start into it is refused.
#[must_use]
pub fn person_line(sim: Option<&SimReport>, control: Option<ControlMode>) -> Option<String> {
    let p = sim?;
    Some(match p.person {
        SimPerson::Operator if p.hand_held => {
            "person: operator, pulling (drag in the top-down view)".to_owned()
        }
        SimPerson::Operator => {
            "person: operator, hands off (drag the object's end in the top-down view)".to_owned()
        }
        SimPerson::Scripted => {
            let what = match p.scenario {
                tandem_core::sim::ScenarioKind::Translate => {
                    format!("translate {:.2} m", p.distance_m)
                }
                tandem_core::sim::ScenarioKind::Arc => format!("arc {:.0}°", p.angle_deg),
            };
            let total = p.start_delay_s + p.move_time_s;
            match p.script_s {
                None => format!("person: scripted {what}, waiting for Start"),
                Some(t) if t >= total => format!("person: scripted {what}, done, holding"),
                Some(t) if t >= p.start_delay_s && control != Some(ControlMode::Running) => {
                    format!(
                        "person: scripted {what}, moving now while the robot stands \
                         ({t:.1} / {total:.1} s): a start into their pull is refused"
                    )
                }
                Some(t) => format!(
                    "person: scripted {what}, {t:.1} / {total:.1} s ({:.0}%)",
                    100.0 * t / total
                ),
            }
        }
    })
}
