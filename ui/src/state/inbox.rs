//! What comes in, applied to the piece it changes: the telemetry
//! connection's events to the live side, and each REST answer, a typed
//! [`Reply`] or the failure, to the editor, the labels, the recordings or
//! the banner's message. Matching is on the reply's type; the request
//! answered adds only what the reply cannot say (which field a patch set,
//! which trial a file belongs to).

use tandem_core::params::{Params, ParamsPatch};
use tandem_core::protocol::trial::TrialReply;

use super::Dashboard;
use crate::api::{ApiFailure, ControlAction, FeedEvent, Reply, Request, Response};
use crate::model::params_form::{patched_field, sets_a_choice};
use crate::model::server_state::ServerState;

impl Dashboard {
    /// Applies an event of the telemetry connection at app time `now_s`;
    /// after a (re)connect everything is read again.
    pub fn on_feed(&mut self, event: &FeedEvent, now_s: f64) {
        self.live.apply(event, now_s);
        if matches!(event, FeedEvent::Opened) {
            self.outbox.push(Request::GetParams);
            self.outbox.push(Request::GetState);
            self.outbox.push(Request::GetTrial);
        }
    }

    /// Applies the answer to a request.
    pub fn on_response(&mut self, Response { request, outcome }: Response) {
        // A 401 anywhere means the token is wrong or missing; any answer
        // that is not one means it is accepted.
        match &outcome {
            Err(e) if e.status == Some(401) => self.live.auth_refused = true,
            Err(e) if e.status.is_none() => {}
            _ => self.live.auth_refused = false,
        }
        match outcome {
            Ok(reply) => self.answered(request, reply),
            Err(e) => self.failed(&request, e),
        }
    }

    /// Takes the server's parameters as the truth: the editor shows them and
    /// requested toggles that they confirm are no longer pending.
    pub fn set_params(&mut self, p: Params) {
        self.pending.confirmed(&p);
        self.params = p;
        self.params_known = true;
        self.form.sync(&p);
    }

    /// The server's typed answer to `request`.
    fn answered(&mut self, request: Request, reply: Reply) {
        match reply {
            Reply::State(state) => {
                let state = ServerState::from_reply(*state);
                if let Some(p) = state.params {
                    self.set_params(p);
                }
                self.server = state;
            }
            Reply::Params(p) => match request {
                Request::PatchParams(patch) => self.patched(&patch, p),
                _ => self.set_params(p),
            },
            Reply::Control(_) | Reply::Automation(_) => self.command_done(),
            Reply::Sim(_) => {}
            Reply::Trial(labels) => match request {
                Request::PutTrial(_) => self.labels_stored(labels),
                _ => self.labels.sync(labels),
            },
            Reply::Recordings(list) => self.recordings.listed(list),
            Reply::Recording(record) => {
                if let Request::GetRecording(name) = request {
                    self.record_came(&name, Some(*record));
                }
            }
            Reply::Csv(csv) => {
                if let Request::GetRecordingCsv(name) = request {
                    self.csv_came(&name, csv);
                }
            }
            Reply::Preflight(reply) => self.preflight.answered(*reply),
            Reply::SignCheck(reply) => {
                self.preflight
                    .gate_changed(reply.start_allowed, reply.held.clone());
                self.sign_check.answered(*reply);
            }
            Reply::Shadow(reply) => {
                self.shadow.confirmed(&reply);
                self.command_done();
            }
            Reply::LagFit(fit) => self.calibration.lag_fitted(*fit),
            Reply::BapFit(fit) => {
                if let Some(p) = fit.applied {
                    self.set_params(p);
                }
                self.calibration.cup_fitted(*fit);
            }
            Reply::Unreadable(why) => self.unreadable(request, &why),
        }
    }

    /// A 2xx answer that is not its route's reply: what was sent stands in
    /// for it where it can, the rest is shown or let be.
    fn unreadable(&mut self, request: Request, why: &str) {
        match request {
            Request::PatchParams(patch) => {
                let p = self.params.patched(&patch);
                self.patched(&patch, p);
            }
            Request::PutTrial(sent) => self.labels_stored(sent),
            Request::Control(_) | Request::Automation(_) => self.command_done(),
            Request::ListRecordings => self
                .recordings
                .listing_failed(format!("the listing did not parse: {why}")),
            Request::GetRecording(name) => self.record_came(&name, None),
            Request::GetPreflight | Request::OverridePreflight(_) => self
                .preflight
                .failed(format!("the pre-flight's answer did not parse: {why}")),
            // Taken (2xx); the next record says which mode is in force.
            Request::PutShadow(_) => self.shadow.asked = None,
            Request::GetSignCheck | Request::StartSignCheck | Request::CancelSignCheck => self
                .sign_check
                .failed(format!("the sign check's answer did not parse: {why}")),
            Request::CalibrateLag(_) | Request::CalibrateBap(_) => self
                .calibration
                .refused(format!("the fit's answer did not parse: {why}")),
            Request::GetState
            | Request::GetParams
            | Request::GetTrial
            | Request::SimHand(_)
            | Request::Scenario(_)
            | Request::GetRecordingCsv(_) => {}
        }
    }

    /// Shows why `request` failed, where it belongs.
    fn failed(&mut self, request: &Request, e: ApiFailure) {
        match request {
            Request::PatchParams(patch) => {
                match e.field.as_deref().or(patched_field(patch)) {
                    Some(name) if !sets_a_choice(patch) => {
                        self.form.refused(name, &e.message);
                    }
                    _ => self.last_error.text = Some(format!("change refused: {e}")),
                }
                self.pending.refused();
            }
            Request::Control(a) => {
                if *a == ControlAction::Manual {
                    self.drive.refused(&e.to_string());
                }
                self.last_error.text = Some(format!("{} failed: {e}", a.as_str()));
            }
            Request::Automation(arm) => {
                let what = if *arm { "arming" } else { "disarming" };
                self.last_error.text = Some(format!("{what} automation failed: {e}"));
            }
            Request::SimHand(_) | Request::Scenario(_) => {
                self.last_error.text = Some(format!("sim: {e}"));
            }
            Request::GetState | Request::GetParams => {
                let why = e.status.map_or(e.message, |c| format!("HTTP {c}"));
                self.server.control = Some(format!("unknown (state: {why})"));
            }
            Request::PutTrial(_) => {
                self.labels.refused(&e.message);
                self.last_error.text = Some(format!("labels refused: {e}"));
            }
            Request::GetTrial => {
                self.last_error.text = Some(format!("reading the labels failed: {e}"));
            }
            Request::ListRecordings => self
                .recordings
                .listing_failed(format!("listing the recordings failed: {e}")),
            Request::GetRecordingCsv(name) => self
                .recordings
                .csv_failed(name, format!("opening {name} failed: {e}")),
            Request::GetRecording(name) => self.record_came(name, None),
            Request::GetPreflight => self.preflight.failed(format!("the pre-flight failed: {e}")),
            Request::OverridePreflight(o) => self.preflight.failed(format!(
                "override of `{}` refused: {}",
                o.check,
                e.with_rule()
            )),
            Request::GetSignCheck => self
                .sign_check
                .failed(format!("reading the sign check failed: {e}")),
            Request::StartSignCheck => self
                .sign_check
                .failed(format!("the sign check refused: {}", e.with_rule())),
            Request::CancelSignCheck => self.sign_check.failed(format!(
                "cancelling the sign check failed: {}",
                e.with_rule()
            )),
            Request::PutShadow(to) => {
                let what = if *to { "entering" } else { "leaving" };
                let why = format!("{what} shadow refused: {}", e.with_rule());
                self.shadow.refused(why.clone());
                self.last_error.text = Some(why);
            }
            Request::CalibrateLag(_) | Request::CalibrateBap(_) => self
                .calibration
                .refused(format!("refused, nothing applied: {e}")),
        }
    }

    /// A patch applied: the server's parameters `p`, the patched field's
    /// editor cleared.
    fn patched(&mut self, patch: &ParamsPatch, p: Params) {
        self.set_params(p);
        if let Some(name) = patched_field(patch) {
            self.form.accepted(name, &self.params);
        }
        self.last_error.text = None;
    }

    /// A command went through: the old error goes, the state is read again.
    fn command_done(&mut self) {
        self.last_error.text = None;
        self.outbox.push(Request::GetState);
    }

    /// The server stored the labels `stored`: shown, and read back.
    fn labels_stored(&mut self, stored: TrialReply) {
        self.labels.accepted(stored);
        self.last_error.text = None;
        self.outbox.push(Request::GetTrial);
    }
}
