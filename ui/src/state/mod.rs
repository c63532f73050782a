//! Everything the panels read and change, minus the connections: the
//! model's pieces put together in one [`Dashboard`]. What comes in is
//! applied to the piece it changes (`inbox.rs`), a trial is opened and left
//! in one place (`review.rs`); the panels draw from it and put the requests
//! they want sent into [`Dashboard::outbox`], which the app sends after the
//! frame.

mod inbox;
mod review;

use tandem_core::control::{ControlMode, EstopPress};
use tandem_core::params::Params;

use crate::api::{ControlAction, HandForce, Request, ScenarioKind};
use crate::model::banner::{Banner, BannerKind, availability};
use crate::model::labels_form::LabelsForm;
use crate::model::last_error::LastError;
use crate::model::live::Live;
use crate::model::params_form::ParamsForm;
use crate::model::path::Path;
use crate::model::pending::PendingModes;
use crate::model::plot_prefs::PlotState;
use crate::model::recordings::RecordingsBrowser;
use crate::model::review::{Marker, Review};
use crate::model::server_state::ServerState;
use crate::model::telemetry::TickRecord;
use crate::model::{ColumnReducer, History};
use crate::probe::Probe;

/// How the plots choose their time window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotWindow {
    /// Following the newest data (otherwise frozen for pan and zoom).
    pub live: bool,
    /// Width of the live window (s).
    pub live_span_s: f64,
    /// The frozen window (s), when not live.
    pub frozen: (f64, f64),
    /// Pixel columns of the plots at the last frame.
    pub columns: usize,
}

impl Default for PlotWindow {
    fn default() -> Self {
        Self {
            live: true,
            live_span_s: 10.0,
            frozen: (0.0, 10.0),
            columns: 600,
        }
    }
}

/// The scenario launcher's inputs (DESIGN §7 keys).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenarioForm {
    /// Which move.
    pub kind: ScenarioKind,
    /// Translate distance (m).
    pub distance_m: f64,
    /// Arc angle (deg).
    pub angle_deg: f64,
    /// Hand move duration (s).
    pub move_time_s: f64,
}

impl Default for ScenarioForm {
    fn default() -> Self {
        Self {
            kind: ScenarioKind::Translate,
            distance_m: 1.0,
            angle_deg: 90.0,
            move_time_s: 3.0,
        }
    }
}

/// Dragging the object's end in the top-down view (sim only).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandDrag {
    /// The force being applied, if a drag is on (renewed to the
    /// transport's fixed-rate sender every frame).
    pub force: Option<HandForce>,
}

/// The dashboard's whole state, one field per piece.
#[derive(Debug)]
pub struct Dashboard {
    /// The live stream, its connection and whether the token is taken.
    pub live: Live,
    /// Decimated series of the last frame.
    pub reducer: ColumnReducer,
    /// The last `GET /api/state`.
    pub server: ServerState,
    /// The server's parameters as last heard.
    pub params: Params,
    /// Whether `params` came from the server yet.
    pub params_known: bool,
    /// The parameter editor.
    pub form: ParamsForm,
    /// Mode switches sent and not yet confirmed.
    pub pending: PendingModes,
    /// The last failed command, shown in the banner.
    pub last_error: LastError,
    /// Plot window.
    pub window: PlotWindow,
    /// Scenario launcher.
    pub scenario: ScenarioForm,
    /// The trial-labels form.
    pub labels: LabelsForm,
    /// Hand drag.
    pub drag: HandDrag,
    /// The e-stop the operator is asked to confirm clearing (Reset while
    /// e-stopped opens the question; only "Clear" sends the reset).
    pub confirm_reset: Option<EstopPress>,
    /// Requests the panels want sent.
    pub outbox: Vec<Request>,
    /// App time now (s), set at the start of each frame.
    pub now_s: f64,
    /// Where the key widgets are (for the browser test).
    pub probe: Probe,
    /// A recorded trial under review; `None` shows the live stream.
    pub review: Option<Review>,
    /// The page paints lite (a software rasteriser, `web_paint.rs`): the
    /// plots then skip their background fill.
    pub paint_lite: bool,
    /// The recordings browser and the trials being fetched.
    pub recordings: RecordingsBrowser,
    /// The plots' choices: extra plots, hidden series, fixed ranges, the
    /// cursor readout and exports.
    pub plots: PlotState,
    /// The manual drive.
    pub drive: crate::model::drive::DriveState,
    /// What the transport knows of the drive connection, this frame.
    pub drive_link: crate::api::DriveLink,
    /// The pre-flight panel (go1 backend).
    pub preflight: crate::model::preflight::Preflight,
    /// The shadow toggle's request and refusal.
    pub shadow: crate::model::shadow::ShadowToggle,
    /// The sign check's progress (go1 backend, in a shadow trial).
    pub sign_check: crate::model::sign_check::SignCheckView,
    /// The barrier's guided calibration.
    pub calibration: crate::model::calibration::Calibration,
}

impl Dashboard {
    /// An empty dashboard with room for `history_secs` at the control rate.
    #[must_use]
    pub fn new(history_secs: f64) -> Self {
        Self {
            live: Live::new(history_secs),
            reducer: ColumnReducer::default(),
            server: ServerState::default(),
            params: Params::default(),
            params_known: false,
            form: ParamsForm::default(),
            pending: PendingModes::default(),
            last_error: LastError::default(),
            window: PlotWindow::default(),
            scenario: ScenarioForm::default(),
            labels: LabelsForm::default(),
            drag: HandDrag::default(),
            confirm_reset: None,
            outbox: Vec::new(),
            now_s: 0.0,
            probe: Probe::default(),
            review: None,
            paint_lite: false,
            recordings: RecordingsBrowser::default(),
            plots: PlotState::default(),
            drive: crate::model::drive::DriveState::default(),
            drive_link: crate::api::DriveLink::default(),
            preflight: crate::model::preflight::Preflight::default(),
            shadow: crate::model::shadow::ShadowToggle::default(),
            sign_check: crate::model::sign_check::SignCheckView::default(),
            calibration: crate::model::calibration::Calibration::default(),
        }
    }

    /// Queues a control action. An e-stop also drops an open question
    /// about clearing an older one.
    pub fn control(&mut self, action: ControlAction) {
        if action == ControlAction::Estop {
            self.confirm_reset = None;
        }
        self.outbox.push(Request::Control(action));
    }

    /// The Reset button: while e-stopped it asks the operator to confirm
    /// clearing the latest e-stop (by number); otherwise it resets at once.
    pub fn reset_pressed(&mut self) {
        match self.live.latest {
            Some(r) if r.control == ControlMode::Estopped && r.estop.is_some() => {
                self.confirm_reset = r.estop;
            }
            _ => self.control(ControlAction::Reset { estop: None }),
        }
    }

    /// The operator confirmed clearing `press`.
    pub fn reset_confirmed(&mut self, press: EstopPress) {
        self.confirm_reset = None;
        self.control(ControlAction::Reset {
            estop: Some(press.seq),
        });
    }

    /// The robot is known to stand still: the newest record is not
    /// running and commands zero velocity (the stop ramp is over), and the
    /// last state read does not say running either. Only then are the
    /// label boxes open for typing, where Space types a space instead of
    /// pressing E-STOP.
    #[must_use]
    pub fn robot_still(&self) -> bool {
        let record_still = self.live.latest.is_none_or(|r| {
            r.control != ControlMode::Running && r.v.iter().all(|v| v.abs() < 1e-9)
        });
        let known = self.live.latest.is_some() || self.server.reply.is_some();
        let polled_still = self
            .server
            .reply
            .as_ref()
            .is_none_or(|s| s.control != ControlMode::Running);
        known && record_still && polled_still
    }

    /// The backend is the simulator (the hand drag and scenarios work).
    #[must_use]
    pub fn is_sim(&self) -> bool {
        let backend = self
            .server
            .backend
            .as_deref()
            .or_else(|| self.live.feed.hello.as_ref().map(|h| h.backend.as_str()));
        backend.is_some_and(|b| b == "sim")
    }

    /// The backend is a robot, the Go1 or the Go2 (the pre-flight panel is
    /// shown).
    #[must_use]
    pub fn is_robot(&self) -> bool {
        let backend = self
            .server
            .backend
            .as_deref()
            .or_else(|| self.live.feed.hello.as_ref().map(|h| h.backend.as_str()));
        backend.is_some_and(|b| b == "go1" || b == "go2")
    }

    /// The time window the plots show now.
    #[must_use]
    pub fn plot_range(&self) -> (f64, f64) {
        if self.window.live {
            // "Live" (or a double-click) while reviewing: the whole trial.
            if let Some(r) = &self.review {
                return (r.a.start_s(), r.a.end_s().max(r.a.start_s() + 0.001));
            }
            let end = self.live.history.time_range().map_or(0.0, |(_, last)| last);
            (end - self.window.live_span_s, end)
        } else {
            self.window.frozen
        }
    }

    /// Seconds since telemetry last arrived (`None` before the first).
    #[must_use]
    pub fn telemetry_age_s(&self) -> Option<f64> {
        self.live.telemetry_age_s(self.now_s)
    }

    /// Whether what is shown is live: connected, telemetry fresh, token
    /// accepted. Otherwise every control but E-STOP is off.
    #[must_use]
    pub fn is_live(&self) -> bool {
        BannerKind::of(&self.live, self.now_s).is_live()
    }

    /// What the state banner says now.
    #[must_use]
    pub fn banner(&self) -> Banner {
        Banner::of(&self.live, &self.server, &self.params, self.now_s)
    }

    /// Whether `action` may be sent now (`Err`: why not).
    ///
    /// # Errors
    /// The reason its button is off, as [`availability`] gives it.
    pub fn availability(&self, action: ControlAction) -> Result<(), String> {
        availability(&self.live, self.now_s, action)?;
        let shadow = self.in_shadow().unwrap_or(false);
        match self.preflight.start_hold(shadow) {
            Some(why) if action == ControlAction::Start => Err(why),
            _ => Ok(()),
        }
    }

    /// The pre-flight's Run button: queues the run unless one is on its
    /// way.
    pub fn run_preflight(&mut self) {
        if self.preflight.run() {
            self.outbox.push(Request::GetPreflight);
        }
    }

    /// The sign check's Start button: queued unless a request is on its
    /// way or one runs.
    pub fn start_sign_check(&mut self) {
        if self.sign_check.start() {
            self.outbox.push(Request::StartSignCheck);
        }
    }

    /// The sign check's Cancel button.
    pub fn cancel_sign_check(&mut self) {
        if self.sign_check.cancel() {
            self.outbox.push(Request::CancelSignCheck);
        }
    }

    /// Reads a running sign check's progress when it is due.
    pub fn poll_sign_check(&mut self) {
        if self.sign_check.poll_due(self.now_s) {
            self.outbox.push(Request::GetSignCheck);
        }
    }

    /// The Override button of `check`: queued with the typed reason, or
    /// the panel says why not.
    pub fn override_check(&mut self, check: &str) {
        if let Ok(body) = self.preflight.override_body(check) {
            self.outbox.push(Request::OverridePreflight(body));
        }
    }

    /// The shadow toggle: asks for the other mode (once known, one
    /// request at a time).
    pub fn toggle_shadow(&mut self) {
        if let Some(to) = self.in_shadow().and_then(|now| self.shadow.toggle(now)) {
            self.outbox.push(Request::PutShadow(to));
        }
    }

    /// Whether shadow mode is in force (`None`: not known yet).
    #[must_use]
    pub fn in_shadow(&self) -> Option<bool> {
        crate::model::shadow::in_force(self.live.latest.as_ref(), &self.server)
    }

    /// The history the plots draw: the trial under review, or the live one.
    #[must_use]
    pub fn plot_history(&self) -> &History {
        self.review
            .as_ref()
            .map_or(&self.live.history, |r| &r.a.history)
    }

    /// The trial overlaid on the plots (B of an A/B comparison) and the
    /// offset (s) added to its times to align it with A.
    #[must_use]
    pub fn plot_overlay(&self) -> Option<(&History, f64)> {
        let r = self.review.as_ref()?;
        r.b.as_ref().map(|b| (&b.history, r.b_offset_s))
    }

    /// The event markers drawn on the plots (review only).
    #[must_use]
    pub fn plot_markers(&self) -> &[Marker] {
        self.review.as_ref().map_or(&[], |r| r.a.markers.as_slice())
    }

    /// The review's playhead (s), drawn as a line on every plot.
    #[must_use]
    pub fn playhead_s(&self) -> Option<f64> {
        self.review.as_ref().map(|r| r.playhead_s)
    }

    /// The record the top-down view and the readouts show: the one at the
    /// playhead in review, the newest live.
    #[must_use]
    pub fn shown_record(&self) -> Option<&TickRecord> {
        match &self.review {
            Some(r) => r.a.record_at(r.playhead_s),
            None => self.live.latest.as_ref(),
        }
    }

    /// The robot path the top-down view draws.
    #[must_use]
    pub fn shown_path(&self) -> &Path {
        self.review.as_ref().map_or(&self.live.path, |r| &r.a.path)
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod robot_tests;
