//! The Drive panel's model: the operator positions the robot
//! between trials while holding a deadman. Each frame the app reads the
//! keyboard (Shift the deadman; W/S, A/D, Q/E the axes) or a gamepad (a
//! shoulder or trigger button the deadman; the sticks the axes) into a
//! [`DriveInput`], and [`DriveState::frame`] turns it into the target the
//! transport holds on `/ws/drive` and the one request a press may need
//! (`POST /api/control/manual`, from idle only). The request waits for the
//! drive socket to be open: the server's entry holds still for one lease
//! waiting for the console's first target, and a page whose socket takes
//! longer than that to open (a busy browser) would lose the drive at once.
//!
//! The robot moves only while a person keeps saying so: no focus, no
//! deadman, a drive the server ended (lease lost, stop, e-stop) or a mode
//! that forbids it all give no target, which the transport sends as a
//! release. A drive the server ended is not restarted while the deadman
//! stays held: the operator lets go and presses again.

use tandem_core::control::{ControlMode, ControlRequest, DriveLimits, transition};
use tandem_core::sim::calibration_trial::YawChirp;

use crate::model::control::ControlAction;
use crate::model::telemetry::TickRecord;

/// A press that has not brought the server into manual drive within this
/// long (s) after the request is given up (lost or refused).
pub const ENTRY_TIMEOUT_S: f64 = 2.0;
/// A press whose drive socket has not opened within this long (s) is
/// given up.
pub const CONNECT_TIMEOUT_S: f64 = 3.0;
/// The measured velocity is the pose's change over at least this long (s).
const MEASURE_SPAN_S: f64 = 0.1;
/// The speed slider's range, as a fraction of the drive's limits.
pub const SPEED_RANGE: (f64, f64) = (0.1, 1.0);

/// The predictive BAP's calibration trial as the console plays it: the
/// guided trial (docs/experiments.md, "A calibration that drops
/// nothing"), ±0.5° of heading swept from 0.5 to 2 Hz over 40 s, at most
/// 0.11 rad/s and 1.4 rad/s², inside the drive's default 0.6 rad/s and
/// 2 rad/s², so its ramp passes it unchanged. It stops, as if the
/// deadman were let go, once the cup's margin f_m falls below
/// [`YawChirp::GUIDED_GUARD_F_M_N`].
pub const CONSOLE_CHIRP: YawChirp = YawChirp::GUIDED;

/// One frame's reading of a deadman and its axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveInput {
    /// The deadman is held.
    pub deadman: bool,
    /// Forward, left, counter-clockwise, each in [-1, 1].
    pub axes: [f64; 3],
}

impl DriveInput {
    /// The keyboard: Shift the deadman; W/S forward and back, A/D left and
    /// right, Q/E turn left and right.
    #[must_use]
    pub fn keys(shift: bool, down: impl Fn(egui::Key) -> bool) -> Self {
        let axis = |plus, minus| f64::from(i8::from(down(plus)) - i8::from(down(minus)));
        Self {
            deadman: shift,
            axes: [
                axis(egui::Key::W, egui::Key::S),
                axis(egui::Key::A, egui::Key::D),
                axis(egui::Key::Q, egui::Key::E),
            ],
        }
    }

    /// Either source: a deadman held on either drives; the axes of the
    /// held one (the keyboard's if both).
    #[must_use]
    pub fn or(self, other: Self) -> Self {
        match (self.deadman, other.deadman) {
            (true, _) => self,
            (false, true) => other,
            (false, false) => Self::default(),
        }
    }
}

/// Where the operator's drive stands.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Session {
    /// No deadman held.
    #[default]
    Off,
    /// Pressed while idle: waiting for the drive socket to open
    /// (`asked` false since `at_s`), then for the server to say manual
    /// after `POST /api/control/manual` (`asked` true, sent at `at_s`).
    Entering {
        /// When the press was made, or the request sent (the app's clock).
        at_s: f64,
        /// `POST /api/control/manual` has been sent.
        asked: bool,
    },
    /// The server drives at the console's targets.
    Driving,
    /// The deadman is held but nothing is driven, and why (the mode
    /// forbids it, the request was refused, the server ended the drive).
    Stopped(String),
}

/// The panel's state.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveState {
    /// The speed asked for at full stick or key, as a fraction of the
    /// drive's limits.
    pub speed: f64,
    /// The session.
    pub session: Session,
    /// The target held now (`None`: nothing, a release).
    pub target: Option<[f64; 3]>,
    /// The robot's velocity in {B} from its pose (v_x, v_y, ω).
    pub measured: Option<[f64; 3]>,
    /// The gamepad in use, by name.
    pub gamepad: Option<String>,
    /// The calibration trial is armed: while the deadman is held the
    /// target is [`CONSOLE_CHIRP`]'s turn on the spot, not the axes.
    pub calibration: bool,
    /// When the chirp of this press began to be driven (the app's clock).
    chirp_from: Option<f64>,
    /// The deadman as last seen (with focus).
    held: bool,
    /// The pose the measured velocity is taken from: (t, pose).
    anchor: Option<(f64, [f64; 3])>,
}

impl Default for DriveState {
    fn default() -> Self {
        Self {
            speed: 0.5,
            session: Session::Off,
            target: None,
            measured: None,
            gamepad: None,
            calibration: false,
            chirp_from: None,
            held: false,
            anchor: None,
        }
    }
}

/// The limits `(v_max_xy, omega_max)` a target must keep: those of the
/// drive connection's hello, else those of the state's report, else the
/// defaults (the server checks them again).
#[must_use]
pub fn limits(hello: Option<(f64, f64)>, report: Option<(f64, f64)>) -> (f64, f64) {
    hello.or(report).unwrap_or_else(|| {
        let d = DriveLimits::default();
        (d.v_max_xy, d.omega_max)
    })
}

impl DriveState {
    /// One frame: `input` with the window's `focused`, whether the state
    /// shown is `live` (fresh telemetry: no driving blind), the newest
    /// record, whether the drive socket is open and the limits
    /// `(v_max_xy, omega_max)`. Returns the control action a press needs
    /// sent, if any; [`target`](Self::target) is what to hold.
    #[allow(clippy::too_many_arguments)] // one frame's readings, each named
    pub fn frame(
        &mut self,
        input: DriveInput,
        focused: bool,
        live: bool,
        record: Option<&TickRecord>,
        link_open: bool,
        limits: (f64, f64),
        now_s: f64,
    ) -> Option<ControlAction> {
        if let Some(r) = record {
            self.measure(r);
        }
        let deadman = focused && input.deadman;
        let mode = record.map(|r| r.control);
        let mut request = None;
        if deadman && !self.held {
            self.session = match mode {
                Some(ControlMode::Idle) => Session::Entering {
                    at_s: now_s,
                    asked: false,
                },
                Some(ControlMode::Manual) => Session::Driving,
                Some(m) => Session::Stopped(match transition(m, ControlRequest::Manual, None) {
                    Err(refused) => format!("not from {}: {}", m.as_str(), refused.rule()),
                    Ok(_) => format!("not from {}", m.as_str()),
                }),
                None => Session::Stopped("no telemetry: the state is unknown".to_owned()),
            };
        } else if !deadman {
            self.session = Session::Off;
        } else {
            self.follow(mode, now_s);
        }
        if deadman && !live && !matches!(self.session, Session::Stopped(_)) {
            self.session = Session::Stopped(
                "the state is not live (no fresh telemetry): release and press again".to_owned(),
            );
        }
        // The trial's guard: the excitation must never take the object
        // toward its limit, whatever the person and cup are.
        let guard = YawChirp::GUIDED_GUARD_F_M_N;
        if let Some(r) = record.filter(|r| r.f_m < guard)
            && self.calibration
            && self.session == Session::Driving
        {
            self.session = Session::Stopped(format!(
                "the cup's margin f_m fell to {:.1} N, below the calibration's guard of {guard} N: the turn stopped; release, and ask the person to hold more loosely",
                r.f_m
            ));
        }
        if let Session::Entering { at_s, asked: false } = self.session {
            if link_open {
                request = Some(ControlAction::Manual);
                self.session = Session::Entering {
                    at_s: now_s,
                    asked: true,
                };
            } else if now_s - at_s > CONNECT_TIMEOUT_S {
                self.session = Session::Stopped(
                    "the drive connection did not open: release and press again".to_owned(),
                );
            }
        }
        self.held = deadman;
        if self.session != Session::Driving {
            // Each press plays the trial from its start.
            self.chirp_from = None;
        }
        self.target = match self.session {
            Session::Entering { .. } if self.calibration => Some([0.0; 3]),
            Session::Driving if self.calibration => {
                let t = now_s - *self.chirp_from.get_or_insert(now_s);
                let w = limits.1;
                let omega = if t < CONSOLE_CHIRP.duration_s {
                    CONSOLE_CHIRP.omega_at(t).clamp(-w, w)
                } else {
                    0.0
                };
                Some([0.0, 0.0, omega])
            }
            Session::Entering { .. } | Session::Driving => {
                let (v, w) = limits;
                let k = self.speed.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
                let a = input.axes.map(|x| x.clamp(-1.0, 1.0) * k);
                Some([a[0] * v, a[1] * v, a[2] * w])
            }
            _ => None,
        };
        request
    }

    /// The server refused `POST /api/control/manual` (why, in its words).
    pub fn refused(&mut self, why: &str) {
        if matches!(self.session, Session::Entering { .. }) {
            self.session = Session::Stopped(format!("manual drive refused: {why}"));
            self.target = None;
        }
    }

    /// How far the calibration trial of this press has played (s), while
    /// it is driven; past [`CONSOLE_CHIRP`]'s length it holds still.
    #[must_use]
    pub fn calibration_s(&self, now_s: f64) -> Option<f64> {
        self.chirp_from
            .filter(|_| self.calibration && self.session == Session::Driving)
            .map(|from| now_s - from)
    }

    /// Whether the deadman is held (with focus).
    #[must_use]
    pub fn is_held(&self) -> bool {
        self.held
    }

    /// The deadman is held: follows the server's mode.
    fn follow(&mut self, mode: Option<ControlMode>, now_s: f64) {
        self.session = match (&self.session, mode) {
            (Session::Entering { .. } | Session::Driving, Some(ControlMode::Manual)) => {
                Session::Driving
            }
            (Session::Entering { at_s, asked: true }, _) if now_s - at_s > ENTRY_TIMEOUT_S => {
                Session::Stopped(
                    "the server did not enter manual drive: release and press again".to_owned(),
                )
            }
            (Session::Driving, m) => Session::Stopped(format!(
                "the drive ended ({}): release the deadman and press it again",
                m.map_or("state unknown", ControlMode::as_str)
            )),
            (s, _) => s.clone(),
        };
    }

    fn measure(&mut self, r: &TickRecord) {
        let p = r.robot_pose;
        match self.anchor {
            Some((t0, _)) if r.t < t0 => self.anchor = Some((r.t, p)),
            Some((t0, p0)) if r.t - t0 >= MEASURE_SPAN_S => {
                let dt = r.t - t0;
                let (dx, dy) = (p[0] - p0[0], p[1] - p0[1]);
                let dth = (p[2] - p0[2] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                // The heading halfway, for a turn during the span.
                let (s, c) = (p0[2] + dth / 2.0).sin_cos();
                self.measured = Some([(c * dx + s * dy) / dt, (-s * dx + c * dy) / dt, dth / dt]);
                self.anchor = Some((r.t, p));
            }
            Some(_) => {}
            None => self.anchor = Some((r.t, p)),
        }
    }
}

// Exact: targets are exact products of the limits.
#[cfg(test)]
#[allow(clippy::float_cmp)]
#[path = "drive_tests.rs"]
mod tests;
