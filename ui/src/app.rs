//! The eframe app: [`App::logic`] drains telemetry and replies into the
//! state, [`App::ui`] draws the panels and sends what they asked for.

use crate::api::{Api, ControlAction, FeedEvent, Request, Response, TelemetryFeed};
use crate::gamepad::GamepadSource;
use crate::model::drive::{self, DriveInput};
use crate::model::recordings::Slot;
use crate::model::review::LoadedTrial;
use crate::state::Dashboard;

/// How often the app re-reads `GET /api/state` (and the parameters), so a
/// script's changes show up here too.
const STATE_POLL_S: f64 = 1.0;

/// State polls in a row that get no answer at all before the app stops
/// trusting an open telemetry socket and reconnects it (at one poll a
/// second, the server's death shows within about this many seconds even
/// when the socket never says so).
const UNANSWERED_POLLS: u32 = 2;

/// What [`App::on_frame`] calls after each drawn frame.
type FrameSink = Box<dyn FnMut(&mut Dashboard, u64)>;

/// The dashboard app, generic over its connections through two traits.
pub struct App {
    api: Box<dyn Api>,
    feed: Box<dyn TelemetryFeed>,
    /// The state the panels draw.
    pub state: Dashboard,
    events: Vec<FeedEvent>,
    replies: Vec<Response>,
    next_poll_s: f64,
    /// `GET /api/state` calls in a row that got no answer.
    unanswered_polls: u32,
    /// The least time between frames (the page's pacing, `pace.rs`;
    /// zero natively).
    pub repaint_floor: std::time::Duration,
    /// Called after each drawn frame: where the probe is published (the
    /// page's canvas, the native console's `--probe-file`), if anywhere.
    frame_sink: Option<FrameSink>,
    /// Where a gamepad is read, if the platform has one.
    gamepad: Option<Box<dyn GamepadSource>>,
}

impl std::fmt::Debug for App {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("App")
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

impl App {
    /// An app on the given connections, keeping `history_secs` of plots.
    #[must_use]
    pub fn new(api: Box<dyn Api>, feed: Box<dyn TelemetryFeed>, history_secs: f64) -> Self {
        Self {
            api,
            feed,
            state: Dashboard::new(history_secs),
            events: Vec::new(),
            replies: Vec::new(),
            next_poll_s: 0.0,
            unanswered_polls: 0,
            repaint_floor: std::time::Duration::ZERO,
            frame_sink: None,
            gamepad: None,
        }
    }

    /// Reads a gamepad for the manual drive from `source` each frame.
    pub fn set_gamepad(&mut self, source: Box<dyn GamepadSource>) {
        self.gamepad = Some(source);
    }

    /// Drains telemetry and replies, polls the state, handles the E-STOP
    /// key. No drawing.
    pub fn logic(&mut self, ctx: &egui::Context) {
        let now = ctx.input(|i| i.time);
        self.state.now_s = now;
        // Space is the E-STOP key everywhere, also while a text box has
        // focus (no parameter needs a space) — except in a trial-label box,
        // which is open for typing only while the robot stands still.
        let typing_label = self.state.labels.focused && self.state.robot_still();
        if !typing_label
            && ctx.input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Space))
        {
            self.state.control(ControlAction::Estop);
        }
        self.drain_feed(now);
        self.drain_replies();
        let driving = self.drive(ctx, now);
        self.state.last_error.stamp(now);
        self.state.poll_sign_check();
        if now >= self.next_poll_s {
            self.next_poll_s = now + STATE_POLL_S;
            self.state.outbox.push(Request::GetState);
            if !self.state.params_known {
                self.state.outbox.push(Request::GetParams);
            }
        }
        self.flush();
        // Live plots move at 30 fps; otherwise wake a few times a second so
        // reconnect timers and state polls keep running.
        // A held deadman is renewed every 20 ms, so a key-up is seen at
        // once and the hold never expires for want of frames.
        let live = self.state.window.live && self.state.live.feed.is_connected();
        let period_ms = match (driving, live) {
            (true, _) => 20,
            (false, true) => 33,
            (false, false) => 250,
        };
        ctx.request_repaint_after(
            std::time::Duration::from_millis(period_ms).max(self.repaint_floor),
        );
    }

    /// The manual drive's frame: reads the keyboard (unless a
    /// text box has it) and the gamepad, with the window's focus, into the
    /// drive's state, queues the press's request and renews the hold.
    /// Returns whether the deadman is held.
    fn drive(&mut self, ctx: &egui::Context, now: f64) -> bool {
        let typing = ctx.egui_wants_keyboard_input();
        let (focused, keys) = ctx.input(|i| {
            let keys = if typing {
                DriveInput::default()
            } else {
                DriveInput::keys(i.modifiers.shift, |k| i.key_down(k))
            };
            (i.focused, keys)
        });
        let pad = self.gamepad.as_mut().and_then(|g| g.poll());
        let s = &mut self.state;
        let input = keys.or(pad.as_ref().map(|p| p.input).unwrap_or_default());
        if s.drive.gamepad.as_deref() != pad.as_ref().map(|p| p.name.as_str()) {
            s.drive.gamepad = pad.map(|p| p.name);
        }
        s.drive_link = self.api.drive_link();
        let report = s
            .server
            .reply
            .as_ref()
            .map(|r| (r.drive.v_max_xy, r.drive.omega_max))
            .filter(|&(v, w)| v > 0.0 && w > 0.0);
        let hello = s.drive_link.hello.map(|h| (h.v_max_xy, h.omega_max));
        let limits = drive::limits(hello, report);
        let live = s.is_live();
        let open = s.drive_link.socket == crate::api::DriveSocket::Open;
        if let Some(action) = s.drive.frame(
            input,
            focused,
            live,
            s.live.latest.as_ref(),
            open,
            limits,
            now,
        ) {
            s.outbox.push(Request::Control(action));
        }
        self.api.hold_drive(s.drive.target, now);
        // For a test or bench outside the window: where the drive stands.
        s.probe.value("drive", format!("{:?}", s.drive.session));
        s.probe.value(
            "drive_link",
            format!(
                "{:?}, {} sent{}",
                s.drive_link.socket,
                s.drive_link.sent,
                s.last_error
                    .text
                    .as_deref()
                    .map_or(String::new(), |e| format!("; last error: {e}"))
            ),
        );
        s.drive.is_held()
    }

    /// Draws every panel, then sends the requests they made.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        crate::panels::dashboard_ui(ui, &mut self.state);
        self.flush();
        // Renewed every frame; the transport posts it at its own rate.
        self.api.hold_hand(self.state.drag.force, self.state.now_s);
        if let Some(sink) = &mut self.frame_sink {
            sink(&mut self.state, ui.ctx().cumulative_frame_nr());
        }
    }

    /// Calls `sink` after each drawn frame with the state and egui's frame
    /// number, to publish the probe where a test or a bench reads it.
    pub fn on_frame(&mut self, sink: impl FnMut(&mut Dashboard, u64) + 'static) {
        self.frame_sink = Some(Box::new(sink));
    }

    /// Writes the probe with each frame's figures to `path` (the native
    /// console's `--probe-file`, for `tandem bench ui --native`).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn write_probe_to(&mut self, path: std::path::PathBuf) {
        let mut file = crate::probe_file::ProbeFile::new(path);
        self.on_frame(move |state, frame| file.frame(state, frame));
    }

    fn flush(&mut self) {
        for request in self.state.outbox.drain(..) {
            self.api.send(request);
        }
    }

    fn drain_feed(&mut self, now: f64) {
        self.events.clear();
        self.feed.poll(&mut self.events);
        for event in self.events.drain(..) {
            self.state.on_feed(&event, now);
        }
    }

    fn drain_replies(&mut self) {
        self.replies.clear();
        self.api.poll(&mut self.replies);
        for response in self.replies.drain(..) {
            if matches!(response.request, Request::GetState) {
                // The polls say whether the server still answers at all.
                match &response.outcome {
                    Ok(_) => self.unanswered_polls = 0,
                    Err(e) if e.status.is_none() => {
                        self.unanswered_polls += 1;
                        if self.unanswered_polls >= UNANSWERED_POLLS
                            && self.state.live.feed.is_connected()
                        {
                            self.unanswered_polls = 0;
                            self.feed.reconnect(&format!(
                                "the server stopped answering ({})",
                                e.message
                            ));
                        }
                    }
                    Err(_) => {}
                }
            }
            self.state.on_response(response);
        }
    }

    /// Opens the server's recorded trial `name` for review (`?trial=NAME`
    /// in the browser, `--trial NAME` natively); the requests leave with
    /// the next frame.
    pub fn open_trial(&mut self, name: &str) {
        self.state.fetch_trial(name, Slot::A);
    }

    /// Reviews a trial already loaded (`--open FILE`).
    pub fn open_loaded(&mut self, trial: LoadedTrial) {
        self.state.open_loaded(trial, Slot::A);
    }
}

impl eframe::App for App {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        Self::logic(self, ctx);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        Self::ui(self, ui);
    }
}
