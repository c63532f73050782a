//! What the server answers, typed: a 2xx body is decoded where the request
//! was made (the transport, off the UI thread natively) into the
//! `tandem_core::protocol` type the server writes for that route. The code
//! that applies an answer then matches on [`Reply`] and never reads JSON.

use serde::de::DeserializeOwned;
use tandem_core::params::Params;
use tandem_core::protocol::calibration::LagFitReply;
use tandem_core::protocol::control::{AutomationReply, ControlReply};
use tandem_core::protocol::preflight::PreflightReply;
use tandem_core::protocol::recordings::{BapFitReply, RecordingList};
use tandem_core::protocol::shadow::ShadowReply;
use tandem_core::protocol::sign_check::SignCheckReply;
use tandem_core::protocol::sim::SimReply;
use tandem_core::protocol::state::StateReply;
use tandem_core::protocol::trial::TrialReply;
use tandem_core::trial::record::TrialRecord;

use super::{ApiFailure, Request};

/// A 2xx answer as its route's reply type.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// `GET /api/state`.
    State(Box<StateReply>),
    /// `GET /api/params`, and `PATCH /api/params` once applied: the whole
    /// parameter set.
    Params(Params),
    /// `POST /api/control/{action}`.
    Control(ControlReply),
    /// `POST /api/automation/arm|disarm`.
    Automation(AutomationReply),
    /// `POST /api/sim/hand` and `POST /api/sim/scenario`.
    Sim(SimReply),
    /// `GET|PUT /api/trial`: the labels the server holds.
    Trial(TrialReply),
    /// `GET /api/recordings`.
    Recordings(RecordingList),
    /// `GET /api/recordings/NAME`: the trial's `NAME.trial.json`.
    Recording(Box<TrialRecord>),
    /// `GET /api/recordings/NAME.csv`: the log, as text (parsed into a
    /// trial by the model).
    Csv(String),
    /// `GET /api/preflight` and `POST /api/preflight/override`: the last
    /// run's report and the Start gate.
    Preflight(Box<PreflightReply>),
    /// `PUT /api/shadow`: shadow mode as the tick that applied it shows it.
    Shadow(ShadowReply),
    /// `GET|POST|DELETE /api/sign-check`: the sign check's progress.
    SignCheck(Box<SignCheckReply>),
    /// `POST /api/calibration/lag`.
    LagFit(Box<LagFitReply>),
    /// `POST /api/calibration/bap`.
    BapFit(Box<BapFitReply>),
    /// A 2xx body that is not its route's reply (a proxy's page, a server
    /// of another version): why, in serde's words.
    Unreadable(String),
}

impl Reply {
    /// Decodes `body`, the 2xx answer to `request`, as its route's reply.
    #[must_use]
    pub fn decode(request: &Request, body: String) -> Self {
        match request {
            Request::GetState => typed(&body, |s| Self::State(Box::new(s))),
            Request::GetParams | Request::PatchParams(_) => typed(&body, Self::Params),
            Request::Control(_) => typed(&body, Self::Control),
            Request::Automation(_) => typed(&body, Self::Automation),
            Request::SimHand(_) | Request::Scenario(_) => typed(&body, Self::Sim),
            Request::GetTrial | Request::PutTrial(_) => typed(&body, Self::Trial),
            Request::ListRecordings => typed(&body, Self::Recordings),
            Request::GetRecording(_) => typed(&body, |r| Self::Recording(Box::new(r))),
            Request::GetRecordingCsv(_) => Self::Csv(body),
            Request::GetPreflight | Request::OverridePreflight(_) => {
                typed(&body, |r| Self::Preflight(Box::new(r)))
            }
            Request::PutShadow(_) => typed(&body, Self::Shadow),
            Request::GetSignCheck | Request::StartSignCheck | Request::CancelSignCheck => {
                typed(&body, |r| Self::SignCheck(Box::new(r)))
            }
            Request::CalibrateLag(_) => typed(&body, |r| Self::LagFit(Box::new(r))),
            Request::CalibrateBap(_) => typed(&body, |r| Self::BapFit(Box::new(r))),
        }
    }
}

/// `body` as a `T`, wrapped; [`Reply::Unreadable`] when it is not one.
fn typed<T: DeserializeOwned>(body: &str, wrap: impl FnOnce(T) -> Reply) -> Reply {
    serde_json::from_str(body).map_or_else(|e| Reply::Unreadable(e.to_string()), wrap)
}

/// A finished request: what was asked and what came back.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// The request this answers.
    pub request: Request,
    /// The typed reply on a 2xx status, or why it failed.
    pub outcome: Result<Reply, ApiFailure>,
}

impl Response {
    /// The answer to `request`: its 2xx body decoded, or the failure.
    #[must_use]
    pub fn new(request: Request, outcome: Result<String, ApiFailure>) -> Self {
        let outcome = outcome.map(|body| Reply::decode(&request, body));
        Self { request, outcome }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::{Api, ControlAction};

    #[test]
    fn each_route_decodes_to_its_reply_type() {
        let params = serde_json::to_string(&Params::default()).expect("json");
        assert_eq!(
            Reply::decode(&Request::GetParams, params),
            Reply::Params(Params::default())
        );
        let control = r#"{"control":"estopped","t":1.5,"estop":{"seq":2,"source":"dashboard"}}"#;
        let Reply::Control(c) =
            Reply::decode(&Request::Control(ControlAction::Estop), control.into())
        else {
            panic!("not a control reply")
        };
        assert_eq!(c.estop.map(|p| p.seq), Some(2));
        assert_eq!(
            Reply::decode(&Request::GetRecordingCsv("t".into()), "t,f\n".into()),
            Reply::Csv("t,f\n".into()),
            "a CSV stays text"
        );
    }

    /// No key is guessed: a body that is not the contract's type is
    /// unreadable, whatever it resembles.
    #[test]
    fn no_key_is_guessed() {
        let guessed = r#"{"backend":{"kind":"sim"},"control_state":"running",
            "link":{"robot":"ok"},"stats":{"missed":2}}"#;
        for body in [guessed, "[]", "nope"] {
            assert!(
                matches!(
                    Reply::decode(&Request::GetState, body.into()),
                    Reply::Unreadable(_)
                ),
                "{body}"
            );
        }
        // A field a later server adds is ignored.
        let mut api = crate::api::fake::FakeServer::new().api();
        api.send(Request::GetState);
        let mut out = Vec::new();
        api.poll(&mut out);
        let Some(Ok(Reply::State(state))) = out.pop().map(|r| r.outcome) else {
            panic!("no state")
        };
        let mut v = serde_json::to_value(&state).expect("json");
        v["added_later"] = serde_json::Value::Bool(true);
        assert!(matches!(
            Reply::decode(&Request::GetState, v.to_string()),
            Reply::State(_)
        ));
    }
}
