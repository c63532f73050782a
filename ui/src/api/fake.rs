//! In-memory stand-ins for the server, for tests and benches: a
//! [`FakeServer`] that answers REST calls at once (validating parameter
//! patches with tandem-core, as the real server does) and records them, and
//! a [`FakeFeed`] the test pushes telemetry into. Every reply and message
//! is built from the `tandem_core::protocol` types the real server writes,
//! so the fake can only send what the server sends; a test
//! holds each reply to the type's schema. The feed's side is in
//! [`fake_feed`](super::fake_feed), re-exported here.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use serde::Serialize;
use tandem_core::control::{ControlMode, EstopPress, EstopSource};
use tandem_core::params::Params;
use tandem_core::protocol::control::ControlReply;
use tandem_core::protocol::error::ErrorBody;
use tandem_core::protocol::recordings::{RecordingInfo, RecordingList};
use tandem_core::protocol::sim::{Person, SimReply};
use tandem_core::protocol::state::{
    Backend, ConnectionReport, EstopState, Links, LoopReply, RealtimeReport, StateReply,
    TelemetryReply,
};
use tandem_core::protocol::trial::TrialLabels;
use tandem_core::trial::record::TrialRecord;

pub use super::fake_feed::{FakeFeed, synthetic_ticks};

mod hardware;
use super::request::ControlAction;
use super::{Api, ApiFailure, Request, Response};

#[derive(Debug, Default)]
struct ServerInner {
    params: Params,
    /// The last control action received (`start`, `stop`, `estop`, `reset`).
    control: String,
    /// The control state it led to.
    mode: ControlMode,
    /// The latest e-stop press.
    estop: Option<EstopPress>,
    /// The trial labels (`GET|PUT /api/trial`).
    labels: TrialLabels,
    sent: Vec<Request>,
    /// Scripted answers for the next PATCH: (status, body).
    next_patch: VecDeque<(u16, String)>,
    /// Gone: every request fails as if nothing listened.
    unreachable: bool,
    /// The simulated person `GET /api/state` reports.
    sim: Option<tandem_core::protocol::state::SimReport>,
    /// Every request is answered 401 (a wrong or missing token).
    token_refused: bool,
    /// Recorded trials (`/api/recordings`): name, CSV, trial file.
    recordings: Vec<(String, String, Option<TrialRecord>)>,
    /// What the console sent on `/ws/drive`, in order.
    drive: Vec<crate::model::hold::Due<[f64; 3]>>,
    /// Automation is armed (`POST /api/automation/arm`).
    automation_armed: bool,
    /// The backend needs the arming (as the robot does).
    automation_required: bool,
    /// Why the recorder cannot write, as `/api/state` says.
    recording_failed: Option<String>,
    /// The robot side: pre-flight and shadow mode.
    hardware: hardware::FakeHardware,
}

/// A fake server shared between the test and the [`FakeApi`] it hands out.
#[derive(Debug, Clone, Default)]
pub struct FakeServer {
    inner: Arc<Mutex<ServerInner>>,
}

impl FakeServer {
    /// A server with the default parameters, idle.
    #[must_use]
    pub fn new() -> Self {
        let server = Self::default();
        server.lock().control = "idle".into();
        server
    }

    /// Says, as the robot's server does, that a script starts the
    /// controller only while automation is armed.
    pub fn require_automation_arming(&self) {
        self.lock().automation_required = true;
    }

    /// Says the recorder cannot write, and why (`None`: it can).
    pub fn set_recording_failed(&self, why: Option<&str>) {
        self.lock().recording_failed = why.map(str::to_owned);
    }

    /// Says, as the robot's server does, that the backend is `go1`, whose
    /// pre-flight runs report `report` and hold Start until one passes or
    /// each failed check is overridden.
    pub fn set_go1(&self, report: tandem_core::protocol::preflight::PreflightReport) {
        let mut s = self.lock();
        s.hardware.go1 = true;
        s.hardware.report = Some(report);
    }

    /// Refuses (409, with `rule`) to leave shadow mode while set.
    pub fn refuse_leaving_shadow(&self, rule: Option<&str>) {
        self.lock().hardware.refuse_leaving = rule.map(str::to_owned);
    }

    /// Shadow mode as the server holds it.
    #[must_use]
    pub fn shadow(&self) -> bool {
        self.lock().hardware.shadow
    }

    /// A client of this server, to give to the app.
    #[must_use]
    pub fn api(&self) -> FakeApi {
        FakeApi {
            server: self.clone(),
            ready: Vec::new(),
            hand: crate::model::hold::HandHold::default(),
            drive: crate::model::hold::Hold::drive(),
            drive_open: false,
        }
    }

    /// What the console sent on `/ws/drive` (targets and releases), in
    /// order.
    #[must_use]
    pub fn drive_sent(&self) -> Vec<crate::model::hold::Due<[f64; 3]>> {
        self.lock().drive.clone()
    }

    /// Answers every request 401 (`true`), as a server does to a page
    /// opened without its token.
    pub fn set_token_refused(&self, refused: bool) {
        self.lock().token_refused = refused;
    }

    /// Sets the simulated person `GET /api/state` reports.
    pub fn set_sim(&self, sim: Option<tandem_core::protocol::state::SimReport>) {
        self.lock().sim = sim;
    }

    /// Every request received, in order.
    #[must_use]
    pub fn sent(&self) -> Vec<Request> {
        self.lock().sent.clone()
    }

    /// The requests that change something (everything but GETs, which the
    /// app also makes on its own to stay in sync).
    #[must_use]
    pub fn commands(&self) -> Vec<Request> {
        self.sent()
            .into_iter()
            .filter(|r| r.method() != "GET")
            .collect()
    }

    /// Forgets the requests received so far.
    pub fn clear_sent(&self) {
        self.lock().sent.clear();
    }

    /// The server's current parameters.
    #[must_use]
    pub fn params(&self) -> Params {
        self.lock().params
    }

    /// The last control action received ("idle" at first).
    #[must_use]
    pub fn control(&self) -> String {
        self.lock().control.clone()
    }

    /// The trial labels the server holds (as the last accepted PUT set
    /// them).
    #[must_use]
    pub fn labels(&self) -> TrialLabels {
        self.lock().labels.clone()
    }

    /// Makes the next `PATCH /api/params` fail with `status` and `body`
    /// whatever it asks (a server rule the dashboard does not know).
    pub fn fail_next_patch(&self, status: u16, body: &str) {
        self.lock().next_patch.push_back((status, body.to_owned()));
    }

    /// Makes every later request fail without an answer (`false`), as when
    /// the server process is gone, or answer again (`true`).
    pub fn set_reachable(&self, reachable: bool) {
        self.lock().unreachable = !reachable;
    }

    /// Adds a recorded trial: its log CSV and, if it has one, its
    /// `NAME.trial.json` (listed with its labels, metrics and `complete`).
    pub fn add_recording(&self, name: &str, csv: String, record: Option<TrialRecord>) {
        self.lock().recordings.push((name.to_owned(), csv, record));
    }

    fn lock(&self) -> MutexGuard<'_, ServerInner> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn answer(&self, request: &Request) -> Result<String, ApiFailure> {
        let mut s = self.lock();
        s.sent.push(request.clone());
        if s.unreachable {
            return Err(ApiFailure::transport("connection refused"));
        }
        if s.token_refused {
            return Err(ApiFailure::from_response(
                401,
                &json(&ErrorBody {
                    error: "missing or wrong token".into(),
                    field: None,
                    rule: None,
                }),
            ));
        }
        match request {
            Request::GetParams => Ok(json(&s.params)),
            Request::GetState => Ok(json(&s.state_reply())),
            Request::PatchParams(patch) => {
                if let Some((status, body)) = s.next_patch.pop_front() {
                    return Err(ApiFailure::from_response(status, &body));
                }
                let mut params = s.params;
                match params.apply(patch) {
                    Ok(()) => {
                        s.params = params;
                        Ok(json(&params))
                    }
                    Err(e) => Err(ApiFailure::from_response(
                        422,
                        &invalid_body(e.field, e.rule),
                    )),
                }
            }
            Request::Control(ControlAction::Start)
                if !s.hardware.shadow && !s.hardware.reply().start_allowed =>
            {
                Err(ApiFailure::from_response(
                    409,
                    &json(&ErrorBody {
                        error: "start held by the pre-flight".into(),
                        field: None,
                        rule: None,
                    }),
                ))
            }
            Request::Control(action) => {
                s.control = action.as_str().to_owned();
                s.mode = match action {
                    ControlAction::Start => ControlMode::Running,
                    ControlAction::Stop | ControlAction::Reset { .. } => ControlMode::Idle,
                    ControlAction::Manual => ControlMode::Manual,
                    ControlAction::Estop => {
                        let seq = s.estop.map_or(1, |p| p.seq + 1);
                        s.estop = Some(EstopPress {
                            seq,
                            source: EstopSource::Dashboard,
                        });
                        ControlMode::Estopped
                    }
                };
                Ok(json(&ControlReply {
                    control: s.mode,
                    t: 0.0,
                    estop: s.estop,
                }))
            }
            Request::Automation(arm) => {
                s.automation_armed = *arm;
                Ok(json(&tandem_core::protocol::control::AutomationReply {
                    armed: *arm,
                    required: s.automation_required,
                }))
            }
            Request::SimHand(_) => Ok(json(&SimReply {
                accepted: true,
                person: Person::Operator,
            })),
            Request::Scenario(r) => Ok(json(&SimReply {
                accepted: true,
                person: r.scenario.into(),
            })),
            Request::GetTrial => Ok(json(&s.labels)),
            Request::ListRecordings => Ok(json(&s.recording_list())),
            Request::GetRecording(name) => match s.recording(name) {
                Some((_, _, Some(record))) => Ok(json(record)),
                _ => Err(not_found()),
            },
            Request::GetRecordingCsv(name) => s
                .recording(name)
                .map(|(_, csv, _)| csv.clone())
                .ok_or_else(not_found),
            Request::GetPreflight => Ok(s.hardware.run()),
            Request::OverridePreflight(o) => s.hardware.override_check(o),
            Request::StartSignCheck => s.hardware.start_sign_check(),
            Request::GetSignCheck => Ok(s.hardware.sign_check_step()),
            Request::CancelSignCheck => s.hardware.cancel_sign_check(),
            Request::PutShadow(to) => {
                let mode = s.mode;
                s.hardware.set_shadow(*to, mode)
            }
            // The fake records nothing: there is no trial to fit.
            Request::CalibrateLag(_) | Request::CalibrateBap(_) => Err(ApiFailure::from_response(
                422,
                &invalid_body(
                    "trial",
                    "must name a recorded trial (`GET /api/recordings`)",
                ),
            )),
            // Validated with tandem-core's rules, as the server does.
            Request::PutTrial(labels) => match labels.validate() {
                Ok(()) => {
                    s.labels = labels.clone();
                    Ok(json(&s.labels))
                }
                Err(e) => Err(ApiFailure::from_response(
                    422,
                    &invalid_body(e.field, e.rule),
                )),
            },
        }
    }
}

/// The server's 422 body (`ApiError::Invalid`): its words, field and rule.
fn invalid_body(field: &str, rule: &str) -> String {
    json(&ErrorBody {
        error: format!("invalid `{field}`: {rule}"),
        field: Some(field.to_owned()),
        rule: Some(rule.to_owned()),
    })
}

/// The server's 404 (`ApiError::NotFound`).
fn not_found() -> ApiFailure {
    ApiFailure::from_response(
        404,
        &json(&ErrorBody {
            error: "no such route (see GET /api/openapi.json)".into(),
            field: None,
            rule: None,
        }),
    )
}

/// A protocol value as the server writes it.
fn json<T: Serialize>(value: &T) -> String {
    serde_json::to_string(value).unwrap_or_default()
}

impl ServerInner {
    fn recording(&self, name: &str) -> Option<&(String, String, Option<TrialRecord>)> {
        self.recordings.iter().find(|(n, _, _)| n == name)
    }

    /// `GET /api/recordings`, as the server lists the trials.
    fn recording_list(&self) -> RecordingList {
        RecordingList {
            dir: Some("recordings".into()),
            recordings: self
                .recordings
                .iter()
                .map(|(name, csv, record)| RecordingInfo {
                    name: name.clone(),
                    csv_bytes: csv.len() as u64,
                    mcap_bytes: 0,
                    files: vec![format!("{name}.csv")],
                    labels: record.as_ref().map(|r| r.labels.clone()),
                    metrics: record.as_ref().and_then(|r| r.metrics),
                    complete: record.as_ref().is_some_and(|r| r.complete),
                })
                .collect(),
            dropped: 0,
        }
    }

    /// `GET /api/state` of an idle sim server with this fake's state.
    fn state_reply(&self) -> StateReply {
        StateReply {
            backend: if self.hardware.go1 {
                Backend::Go1
            } else {
                Backend::Sim
            },
            control: self.mode,
            bap: self.params.bap,
            damping_mode: self.params.damping_mode,
            params: self.params,
            detached: false,
            shadow: self.hardware.shadow,
            estop: self.estop.map(|p| EstopState {
                seq: p.seq,
                source: p.source,
                latched: self.mode == ControlMode::Estopped,
            }),
            automation: tandem_core::protocol::control::AutomationReply {
                armed: self.automation_armed,
                required: self.automation_required,
            },
            recording_failed: self.recording_failed.clone(),
            t: 0.0,
            links: Links::default(),
            hardware: None,
            loop_stats: LoopReply {
                period_us: 2000.0,
                stats: tandem_core::loop_stats::LoopStatsSnapshot {
                    ticks: 1000,
                    ..Default::default()
                },
                realtime: RealtimeReport::default(),
            },
            telemetry: TelemetryReply::default(),
            connections: ConnectionReport::default(),
            sim: self.sim,
            drive: tandem_core::protocol::drive::DriveReport::default(),
            foxglove: None,
            lag: tandem_core::protocol::state::LagReport::default(),
            ros2: None,
        }
    }
}

/// The [`Api`] of a [`FakeServer`]: answers on the next poll.
#[derive(Debug)]
pub struct FakeApi {
    server: FakeServer,
    ready: Vec<Response>,
    /// The hand, timed by the app's clock (the fake's timer is the frame).
    hand: crate::model::hold::HandHold,
    /// The drive, timed the same way.
    drive: crate::model::hold::Hold<[f64; 3]>,
    /// A drive message has been sent (the fake's socket is open).
    drive_open: bool,
}

impl Api for FakeApi {
    fn send(&mut self, request: Request) {
        let outcome = self.server.answer(&request);
        self.ready.push(Response::new(request, outcome));
    }

    fn poll(&mut self, out: &mut Vec<Response>) {
        out.append(&mut self.ready);
    }

    fn hold_hand(&mut self, force: Option<crate::api::HandForce>, now_s: f64) {
        self.hand.renew(force, now_s);
        if let Some(due) = self.hand.due(now_s) {
            self.send(Request::SimHand(due.force()));
        }
    }

    fn hold_drive(&mut self, target: Option<[f64; 3]>, now_s: f64) {
        self.drive.renew(target, now_s);
        if let Some(due) = self.drive.due(now_s) {
            self.drive_open = true;
            self.server.lock().drive.push(due);
        }
    }

    fn drive_link(&self) -> crate::api::DriveLink {
        let limits = tandem_core::control::DriveLimits::default();
        let mut link = crate::api::DriveLink::default();
        if self.drive_open {
            link.on_open();
            link.sent = self
                .server
                .lock()
                .drive
                .iter()
                .filter(|d| matches!(d, crate::model::hold::Due::Send(_)))
                .count() as u64;
            link.hello = Some(crate::api::DriveHello {
                v_max_xy: limits.v_max_xy,
                omega_max: limits.omega_max,
                lease_ms: limits.lease_ms,
            });
        }
        link
    }
}

#[cfg(test)]
mod tests;
